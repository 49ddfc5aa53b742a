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


def extrapolate(pts, order):
    """Least-squares y = y0 + c h^order over the points (h, y, sem); y0 and its error."""
    xs = [h ** order for h, _, _ in pts]
    ys = [y for _, y, _ in pts]
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    c = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else 0.0
    y0 = my - c * mx
    sem = math.sqrt(sum(s * s for _, _, s in pts) / n ** 2) if n else math.nan
    return y0, sem


STATS = [("ke", "ke_sem", "mean KE per particle"), ("angle_deg", "angle_sem", "angle of repose"),
         ("flow", "flow_sem", "flowing-layer speed")]


def drum_long(rs):
    """Per variant: the deviations from the dt -> 0 extrapolation, and the pass marks."""
    res = {}
    for method, name, order in VARIANTS:
        d = by(rs, method)
        fine = [f for f in FRACTIONS if f >= 50 and f in d and not math.isnan(num(d[f]["ke"]))]
        ext = {}
        for col, semcol, _ in STATS:
            pts = [(1.0 / f, num(d[f][col]), num(d[f][semcol])) for f in fine]
            ext[col] = extrapolate(pts, order)
        res[method] = (d, ext)
    return res


def drum_passes(r, ext):
    """Within 1 % of the extrapolation, or (when the noise is larger) within 2 sigma."""
    ok = True
    for col, semcol, _ in STATS:
        y, s = num(r[col]), num(r[semcol])
        y0, s0 = ext[col]
        if math.isnan(y):
            return False
        dev = abs(y - y0) / abs(y0)
        noise = 2 * math.sqrt((0 if math.isnan(s) else s) ** 2 + s0 ** 2) / abs(y0)
        ok = ok and dev <= max(CRITERIA["drum"], noise)
    return ok


def long_tables(rs):
    res = drum_long(rs)
    out = []
    for method, name, order in VARIANTS:
        d, ext = res[method]
        out += [f"Verlet, damping velocity `{name}` (extrapolated in dt^{order} over t_c/50..t_c/200: "
                + ", ".join(f"{lab} {ext[c][0]:.4g} ± {ext[c][1]:.2g}" for c, _, lab in STATS) + ")", "",
                "| dt | mean KE | angle of repose | flow speed | energy residual / rev | CPU s | within bound |",
                "|---|---|---|---|---|---|---|"]
        for f in FRACTIONS:
            r = d.get(f)
            if not r:
                continue
            if math.isnan(num(r["ke"])):
                out.append(f"| t_c/{f:g} | blow-up | | | | | no |")
                continue
            cells = []
            for col, semcol, _ in STATS:
                y0 = ext[col][0]
                cells.append(f"{num(r[col]):.4g} ({pct((num(r[col]) - y0) / y0, 1)} ± {100 * num(r[semcol]) / abs(y0):.1f} %)")
            out.append(f"| t_c/{f:g} | " + " | ".join(cells) +
                       f" | {num(r['residual_per_rev']):.3g} | {num(r['cpu_s']):.3g} | "
                       f"{'yes' if drum_passes(r, ext) else 'no'} |")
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
    finer dt meet every criterion; and its cost against t_c/200."""
    drum = drum_long(lng)
    result = {}
    for method, name, _ in VARIANTS:
        h, o = by(head, method), by(obl, method)
        d, ext = drum[method]
        marks = {}
        for f in FRACTIONS:
            a, b, r = h.get(f), o.get(f), d.get(f)
            if not a or not b or not r:
                marks[f] = False
                continue
            marks[f] = (abs(num(a["e_err"])) <= CRITERIA["e"] and abs(num(a["tc_err"])) <= CRITERIA["tc"]
                        and abs(num(b["speed_err"])) <= CRITERIA["speed"]
                        and abs(num(b["spin_err"])) <= CRITERIA["spin"]
                        and abs(num(b["angle_err_deg"])) <= CRITERIA["angle_deg"] and drum_passes(r, ext))
        fmin = None
        for f in reversed(FRACTIONS):
            if not marks[f]:
                break
            fmin = f
        cost = None
        if fmin is not None and fmin in d and 200 in d:
            cost = num(d[200]["cpu_s"]) / num(d[fmin]["cpu_s"])
        result[method] = (name, fmin, cost, marks)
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
    for method, (name, fmin, cost, marks) in b.items():
        lines.append(f"- `damping_velocity = {name}`: " +
                     (f"dt ≤ **t_c/{fmin:g}**; t_c/200 costs {cost:.1f}× as much CPU (drum, measured)"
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
