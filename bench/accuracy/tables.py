#!/usr/bin/env python3
"""Rewrites the tables of docs/accuracy.md from the study's CSV files.

usage: tables.py docs/accuracy.md docs/accuracy ELAPSED_SECONDS

Each table sits between <!-- study:NAME --> and <!-- /study:NAME --> in the
document; the text around them is left alone. The accuracy bound is computed
here from the criteria in CRITERIA, so the number at the top of the document
is always the one the committed CSV files give."""
import csv
import math
import re
import sys

# the tolerances the bound is held to (docs/accuracy.md, "The bound")
CRITERIA = {"e": 0.005, "tc": 0.01, "speed": 0.01, "spin": 0.01, "angle_deg": 0.5, "drum": 0.01}
FRACTIONS = [5, 7, 10, 14, 20, 30, 50, 70, 100, 140, 200]
VARIANTS = [("verlet-half", "half", 1), ("verlet-pred", "predicted", 2)]


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def pct(x, digits=2):
    return "—" if math.isnan(x) else f"{100 * x:+.{digits}f} %"


def sci(x):
    return "—" if math.isnan(x) else f"{x:.2e}"


def by(rs, method):
    return {num(r["param"]): r for r in rs if r["method"] == method}


def headon_tables(rs):
    h, p = by(rs, "verlet-half"), by(rs, "verlet-pred")
    out = ["| dt | e, half | t_c, half | e, predicted | t_c, predicted | CPU per collision (pred.) |",
           "|---|---|---|---|---|---|"]
    for f in FRACTIONS:
        a, b = h.get(f), p.get(f)
        if not a or not b:
            continue
        out.append(f"| t_c/{f:g} | {pct(num(a['e_err']))} | {pct(num(a['tc_err']))} | "
                   f"{pct(num(b['e_err']))} | {pct(num(b['tc_err']))} | {1e6 * num(b['cpu_s']):.0f} µs |")
    pairs = sorted({r["method"] for r in rs if r["method"].startswith("arkode-")},
                   key=lambda m: [r["method"] for r in rs].index(m))
    out += ["", "| rtol | " + " | ".join(f"{m[7:]}: e error, evals" for m in pairs) + " |",
            "|---|" + "---|" * len(pairs)]
    tables = {m: by(rs, m) for m in pairs}
    for e in range(3, 11):
        t = 10.0 ** -e
        cells = []
        for m in pairs:
            r = tables[m].get(t)
            cells.append("failed" if not r or math.isnan(num(r["e_err"]))
                         else f"{sci(abs(num(r['e_err'])))}, {num(r['force_evals']):.0f}")
        out.append(f"| 1e-{e} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def oblique_tables(rs):
    h, p = by(rs, "verlet-half"), by(rs, "verlet-pred")
    out = ["| dt | speed, half | angle, half | spin, half | speed, pred. | angle, pred. | spin, pred. |",
           "|---|---|---|---|---|---|---|"]
    for f in FRACTIONS:
        a, b = h.get(f), p.get(f)
        if not a or not b:
            continue
        out.append(f"| t_c/{f:g} | {pct(num(a['speed_err']))} | {num(a['angle_err_deg']):+.3f}° | "
                   f"{pct(num(a['spin_err']))} | {pct(num(b['speed_err']))} | "
                   f"{num(b['angle_err_deg']):+.3f}° | {pct(num(b['spin_err']))} |")
    d = by(rs, "arkode-DP5(4)")
    out += ["", "| ARKODE DP5(4) rtol | speed | angle | spin | force evaluations |", "|---|---|---|---|---|"]
    for t in sorted(d, reverse=True):
        r = d[t]
        out.append(f"| {t:g} | {sci(num(r['speed_err']))} | {sci(num(r['angle_err_deg']))}° | "
                   f"{sci(num(r['spin_err']))} | {num(r['force_evals']):.0f} |")
    return "\n".join(out)


def short_tables(rs):
    out = ["| method | dt or interval | rtol | rms error / d_s | largest / d_s | CPU s |", "|---|---|---|---|---|---|"]
    for r in rs:
        m, prm = r["method"], num(r["param"])
        if m == "arkode-interval":
            cols = (f"ARKODE DP5(4)", f"interval t_c/{prm:g}", "1e-8")
        elif m.startswith("arkode"):
            cols = (f"ARKODE {m[7:]}", "interval t_c/160", f"{prm:g}")
        else:
            cols = (m, f"t_c/{prm:g}", "")
        out.append(f"| {cols[0]} | {cols[1]} | {cols[2]} | {sci(num(r['rms_err_d']))} | "
                   f"{sci(num(r['max_err_d']))} | {num(r['cpu_s']):.3g} |")
    return "\n".join(out)


STATS = [("ke", "mean KE per particle"), ("angle_deg", "angle of repose"),
         ("flow", "flowing-layer speed")]


def drum_reference(rs):
    """The dt -> 0 value of each statistic and its noise. The runs at
    t_c/50..t_c/200 of both variants differ by far more than any trend in dt
    (docs/accuracy.md), so their mean is the estimate and their spread (one
    standard deviation of a single run) the noise of one window."""
    fine = [r for r in rs if r["method"].startswith("verlet") and num(r["param"]) >= 50
            and not math.isnan(num(r["ke"]))]
    ref = {}
    for col, _ in STATS:
        ys = [num(r[col]) for r in fine]
        m = sum(ys) / len(ys)
        sd = math.sqrt(sum((y - m) ** 2 for y in ys) / (len(ys) - 1)) if len(ys) > 1 else math.nan
        ref[col] = (m, sd, len(ys))
    return ref


def drum_resolved(r, ref):
    """True when some statistic differs from the fine-dt mean by more than twice
    the run-to-run noise (a dt effect the study can see)."""
    if math.isnan(num(r["ke"])):
        return True
    return any(abs(num(r[c]) - ref[c][0]) > 2 * ref[c][1] for c, _ in STATS)


def long_tables(rs):
    ref = drum_reference(rs)
    out = ["Fine-dt mean (t_c/50 … t_c/200, both variants, "
           f"{ref['ke'][2]} runs) ± the spread of one run: "
           + ", ".join(f"{lab} {ref[c][0]:.4g} ± {ref[c][1]:.2g} ({100 * ref[c][1] / ref[c][0]:.1f} %)"
                       for c, lab in STATS), ""]
    for method, name, order in VARIANTS:
        d = by(rs, method)
        out += [f"Verlet, damping velocity `{name}`:", "",
                "| dt | mean KE | angle of repose (°) | flow speed | energy residual / rev | CPU s | differs beyond 2σ |",
                "|---|---|---|---|---|---|---|"]
        for f in FRACTIONS:
            r = d.get(f)
            if not r:
                continue
            if math.isnan(num(r["ke"])):
                out.append(f"| t_c/{f:g} | blow-up | | | | | yes |")
                continue
            cells = [f"{num(r[c]):.4g} ({pct((num(r[c]) - ref[c][0]) / ref[c][0], 1)})" for c, _ in STATS]
            out.append(f"| t_c/{f:g} | " + " | ".join(cells) +
                       f" | {num(r['residual_per_rev']):.3g} | {num(r['cpu_s']):.3g} | "
                       f"{'yes' if drum_resolved(r, ref) else 'no'} |")
        out.append("")
    return "\n".join(out).rstrip()


def stiff_tables(rs):
    out = ["| case | method | rtol | CPU s | RHS evaluations | steps | relative error |", "|---|---|---|---|---|---|---|"]
    for r in rs:
        out.append(f"| {r['case']} | {r['method']} | {r['rtol']} | {num(r['cpu_s']):.3g} | {r['rhs_evals']} | "
                   f"{r['steps']} | {sci(num(r['rel_err']))} |")
    return "\n".join(out)


def bound(head, obl, lng):
    """Per variant, the largest dt (smallest fraction F) such that F and every
    finer dt meet the criteria of problems 1 and 2; its cost against t_c/200
    from the drum's CPU times. The drum statistics cannot be resolved to
    CRITERIA["drum"] (docs/accuracy.md), so they only report whether the chosen
    dt differs from the fine-dt runs beyond the noise."""
    ref = drum_reference(lng)
    result = {}
    for method, name, _ in VARIANTS:
        h, o, d = by(head, method), by(obl, method), by(lng, method)
        marks = {}
        for f in FRACTIONS:
            a, b = h.get(f), o.get(f)
            marks[f] = bool(a and b and abs(num(a["e_err"])) <= CRITERIA["e"]
                            and abs(num(a["tc_err"])) <= CRITERIA["tc"]
                            and abs(num(b["speed_err"])) <= CRITERIA["speed"]
                            and abs(num(b["spin_err"])) <= CRITERIA["spin"]
                            and abs(num(b["angle_err_deg"])) <= CRITERIA["angle_deg"])
        fmin = None
        for f in reversed(FRACTIONS):
            if not marks[f]:
                break
            fmin = f
        cost = resolved = None
        if fmin is not None and fmin in d and 200 in d:
            cost = num(d[200]["cpu_s"]) / num(d[fmin]["cpu_s"])
            resolved = drum_resolved(d[fmin], ref)
        result[method] = (name, fmin, cost, resolved)
    return result


def replace(doc, name, text):
    pat = re.compile(r"(<!-- study:%s -->\n).*?(<!-- /study:%s -->)" % (name, name), re.S)
    if not pat.search(doc):
        sys.exit(f"tables.py: docs/accuracy.md has no <!-- study:{name} --> block")
    return pat.sub(lambda m: m.group(1) + text + "\n" + m.group(2), doc)


def main():
    doc_path, data, elapsed = sys.argv[1], sys.argv[2], sys.argv[3]
    head, obl = rows(f"{data}/headon.csv"), rows(f"{data}/oblique.csv")
    short, lng, stiff = rows(f"{data}/drum_short.csv"), rows(f"{data}/drum_long.csv"), rows(f"{data}/stiff.csv")
    b = bound(head, obl, lng)
    best = min((v for v in b.values() if v[1]), key=lambda v: (v[1], v[0] != "predicted"), default=None)
    lines = []
    for method, (name, fmin, cost, resolved) in b.items():
        lines.append(f"- `damping_velocity = {name}`: " +
                     (f"dt ≤ t_c/{fmin:g}; t_c/200 costs {cost:.1f}× its CPU time (drum, measured); its drum "
                      f"statistics {'differ' if resolved else 'do not differ'} from the fine-dt runs beyond the noise"
                      if fmin else "no dt in the range meets every tolerance"))
    text = ""
    if best:
        text += (f"**Accuracy bound: dt = t_c / {best[1]:g}** with `damping_velocity = {best[0]}` "
                 f"(t_c: the lightest pair's collision time, `tb_scene_contact_time`).\n\n")
    text += "\n".join(lines) + f"\n\nRegenerated by `sh bench/accuracy/run.sh` in {int(elapsed)} s (one core)."
    with open(doc_path) as f:
        doc = f.read()
    for name, t in [("bound", text), ("headon", headon_tables(head)), ("oblique", oblique_tables(obl)),
                    ("drum_short", short_tables(short)), ("drum_long", long_tables(lng)),
                    ("stiff", stiff_tables(stiff))]:
        doc = replace(doc, name, t)
    with open(doc_path, "w") as f:
        f.write(doc)


if __name__ == "__main__":
    main()
