"""tumbler-analyze health, alone and as the report's run-health section, on a
real tiny run (the 12-long demo drum at omega = 2, three revolutions).

- health.csv has one row per recorded revolution with the values h5py reads
  from observables/{energy_residual,max_overlap,pair_contacts,wall_contacts};
- the verdict's largest |residual| and largest overlap, and their grades,
  are what numpy finds in those series against the limits read here from
  engine/physics/guard_limits.h (TB_GUARD_RESIDUAL, TB_BLOWUP_OVERLAP, which
  health.h includes) and docs/accuracy.md's 0.2;
- the report has a "health" section, ok, with its plot, and the numbers
  table carries the verdict line;
- a file without the scalars (frames only, written by h5py) exits 2 naming
  observables/energy_residual; in a report of a run whose run.h5 lacks them
  (another code's file: the residual and overlap series removed, the
  energies kept) the section says "not run" and why, never "FAILED".
"""
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import analyze_common as ac  # noqa: E402
from analyze_common import TUMBLER, WORK, analyze, check, png_size, read_csv  # noqa: E402

import h5py  # noqa: E402
import numpy as np  # noqa: E402

SRC = os.environ.get("SRC") or ac.fail("SRC not set")


def guard_limit(name):
    text = open(os.path.join(SRC, "engine", "physics", "guard_limits.h")).read()
    m = re.search(r"#define %s ([0-9.]+)" % name, text)
    check(m, "engine/physics/guard_limits.h has no %s" % name)
    return float(m.group(1))


def make_run(name):
    text = open(os.path.join(SRC, "runs", "demo.scene")).read().split("\n[output]")[0]
    text = re.sub(r"(?m)^length = 24$", "length = 12", text)
    text = re.sub(r"(?m)^omega = 0.2$", "omega = 2", text)
    check("length = 12" in text and "omega = 2\n" in text, "demo.scene changed its drum lines")
    scene = os.path.join(WORK, name + ".scene")
    open(scene, "w").write(text + "\n[output]\nprofile_every = 1\nframe_every = 1\n")
    rd = os.path.join(WORK, name)
    shutil.rmtree(rd, ignore_errors=True)
    for args in (["init", scene, rd], ["advance", rd, "--to-rev", "3", "--threads", "1"]):
        r = subprocess.run([TUMBLER] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        check(r.returncode == 0, "tumbler %s: %s" % (" ".join(args), r.stderr))
    return rd


def grade(v, ok, limit):
    return "BEYOND THE GUARD'S LIMIT" if not abs(v) < limit else ("ok" if abs(v) < ok else "large")


def main():
    os.makedirs(WORK, exist_ok=True)
    rd = make_run("hrun")
    with h5py.File(os.path.join(rd, "output", "run.h5"), "r") as f:
        obs = {k: f["observables/%s/value" % k][...] for k in
               ("energy_residual", "max_overlap", "pair_contacts", "wall_contacts")}
        step = f["observables/energy_residual/step"][...]
    check(len(step) == 3, "3 revolutions, %d scalar samples" % len(step))

    out = os.path.join(WORK, "h")
    r = analyze("health", rd, "-o", out)
    _, head, data = read_csv(out + ".csv")
    check(head[0].startswith("revolution") and head[2].startswith("energy_residual"), "health.csv header %s" % head)
    check(len(data) == 3, "health.csv rows: %s" % data)
    for i, row in enumerate(data):
        check(abs(float(row[0]) - (i + 1)) < 0.01, "row %d revolution %s" % (i, row[0]))
        check(int(row[1]) == int(step[i]), "row %d step %s, h5py %d" % (i, row[1], step[i]))
        check(abs(float(row[2]) - obs["energy_residual"][i]) <= 1e-9 * max(1, abs(obs["energy_residual"][i])),
              "row %d residual %s, h5py %r" % (i, row[2], obs["energy_residual"][i]))
        check(abs(float(row[3]) - obs["max_overlap"][i]) <= 1e-9, "row %d overlap %s" % (i, row[3]))
        check(int(row[4]) == int(obs["pair_contacts"][i]) and int(row[5]) == int(obs["wall_contacts"][i]),
              "row %d contacts %s %s" % (i, row[4], row[5]))
    w, h = png_size(out + ".png")
    check(w == 1200 and h == 900, "health.png is %dx%d" % (w, h))

    res = obs["energy_residual"][np.argmax(np.abs(obs["energy_residual"]))]
    ov = float(np.max(obs["max_overlap"]))
    glim, olim = guard_limit("TB_GUARD_RESIDUAL"), guard_limit("TB_BLOWUP_OVERLAP")
    m = re.search(r"largest \|residual\| (\S+)", r.stdout)
    check(m and abs(float(m.group(1)) - res) <= 1e-3 * abs(res), "residual in %r, numpy %g" % (r.stdout, res))
    m = re.search(r"largest overlap (\S+) d", r.stdout)
    check(m and abs(float(m.group(1)) - ov) <= 1e-3 * ov, "overlap in %r, numpy %g" % (r.stdout, ov))
    check("guard trips at %g" % glim in r.stdout and "guard's %g d" % olim in r.stdout,
          "the verdict's limits are not engine/physics/guard_limits.h's %g, %g: %r" % (glim, olim, r.stdout))
    gr, go = grade(res, 0.2, glim), grade(ov, 0.5 * olim, olim)
    first = r.stdout.splitlines()[0]
    want = "health: %s: energy residual %s, largest overlap %s over 3 revolutions" % (
        "ok" if gr == go == "ok" else "WARNING", gr, go)
    check(first == want, "verdict %r, want %r" % (first, want))

    # the report's section and its line in the numbers table
    d = os.path.join(WORK, "rep")
    analyze("report", rd, "-o", d)
    page = open(os.path.join(d, "index.html")).read()
    sec = re.search(r'<section id="health">(.*?)</section>', page, re.S)
    check(sec and '<span class="ok">ok</span>' in sec.group(1) and 'src="health.png"' in sec.group(1),
          "report health section: %r" % (sec.group(1)[:400] if sec else None))
    num = re.search(r'<section id="numbers">(.*?)</section>', page, re.S).group(1)
    check("run health" in num and first[len("health: "):] in num.replace("&#39;", "'"),
          "numbers table lacks the verdict: %r" % num[-600:])

    # a file with energies but no residual or overlap series: the report
    # says the section is not run, not that it failed
    other = os.path.join(WORK, "other")
    shutil.rmtree(other, ignore_errors=True)
    shutil.copytree(rd, other)
    with h5py.File(os.path.join(other, "output", "run.h5"), "r+") as f:
        check("observables/kinetic_energy" in f or "observables/energy" in f or len(f["observables"]) > 2,
              "run.h5 has other observables: %s" % list(f["observables"]))
        del f["observables/energy_residual"]
        del f["observables/max_overlap"]
    d2 = os.path.join(WORK, "rep_other")
    analyze("report", other, "-o", d2)
    page = open(os.path.join(d2, "index.html")).read()
    sec = re.search(r'<section id="health"([^>]*)>(.*?)</section>', page, re.S)
    check(sec and "not run" in sec.group(2) and "observables/energy_residual" in sec.group(2)
          and "FAILED" not in sec.group(2) and "failed" not in sec.group(1) + sec.group(2),
          "health section of a file without the series: %r" % (sec.group(0)[:600] if sec else None))
    num = re.search(r'<section id="numbers">(.*?)</section>', page, re.S).group(1)
    check("not recorded in this file" in num and "did not succeed" not in num.split("run health")[1],
          "numbers table, run health of a file without the series: %r" % num[-400:])

    # frames only, no scalars
    path = os.path.join(WORK, "frames_only.h5")
    ac.write_frames(path, np.zeros((1, 2, 3)) + [[[0, 0, 3], [0, 0, 6]]], [0, 1], [1.0, 1.0], 5.0, 10.0)
    r = analyze("health", path, "-o", os.path.join(WORK, "h2"), status=2)
    check("observables/energy_residual" in r.stderr, "message: %r" % r.stderr)
    print("test_analyze_report_health: %d checks passed" % ac.checks)


if __name__ == "__main__":
    main()
