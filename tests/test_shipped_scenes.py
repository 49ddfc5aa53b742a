"""Every scene the tree ships (runs/*.scene, runs/validation/*.scene) is
accepted by `tumbler init`, gives the particle counts the documents quote
(README, docs/scene.md, docs/validation.md), and fills the species in equal
volumes, as MODEL.md's fill rule says: N_c <d_c^3> the same for every species
to within one particle of the largest (the counts are rounded by largest
remainder), <d^3> of the uniform diameter range [d_c - spread, d_c].

The stress scenes (runs/stress) are the heavy stress matrix's.
Environment (ctest): TUMBLER, SRC, WORK.
"""
import configparser
import glob
import os
import re
import shutil
import subprocess
import sys

TUMBLER = os.environ["TUMBLER"]
SRC = os.environ["SRC"]
WORK = os.environ["WORK"]

# name: (N, {species: count}), as quoted in the documents
EXPECTED = {
    "A": (31408, {"b": 2231, "m": 8737, "s": 20440}),
    "B": (47008, {"b": 3338, "m": 13077, "s": 30593}),
    "C": (47520, {"b": 3375, "m": 13219, "s": 30926}),
    "binary": (31408, {"b": 3090, "s": 28318}),
    "demo": (660, {"b": 47, "m": 184, "s": 429}),
    "axial-3species": (15600, {"b": 1108, "m": 4340, "s": 10152}),
    "axial-2species": (15600, {"b": 1535, "s": 14065}),
    "radial-seed1": (5940, {"b": 422, "m": 1652, "s": 3866}),
    "radial-seed2": (5940, {"b": 422, "m": 1652, "s": 3866}),
    "radial-seed3": (5940, {"b": 422, "m": 1652, "s": 3866}),
    "radial30-seed1": (2080, {"b": 148, "m": 578, "s": 1354}),
    "radial30-seed2": (2080, {"b": 148, "m": 578, "s": 1354}),
    "radial30-seed3": (2080, {"b": 148, "m": 578, "s": 1354}),
    # sensitivity runs (docs/validation.md): the other cap reading, and the
    # paper's particle count per length (paper_n_fill.py)
    "radial30-capsum-seed1": (2080, {"b": 148, "m": 578, "s": 1354}),
    "radial30-capsum-seed2": (2080, {"b": 148, "m": 578, "s": 1354}),
    "radial30-capsum-seed3": (2080, {"b": 148, "m": 578, "s": 1354}),
    "radial30-paperN-seed1": (1980, {"b": 141, "m": 550, "s": 1289}),
    "radial30-paperN-seed2": (1980, {"b": 141, "m": 550, "s": 1289}),
    "radial30-paperN-seed3": (1980, {"b": 141, "m": 550, "s": 1289}),
    "runC": (47520, {"b": 3375, "m": 13219, "s": 30926}),
}
failures = 0


def check(ok, msg):
    global failures
    if not ok:
        failures += 1
        print("test_shipped_scenes: FAIL: " + msg, file=sys.stderr)


def mean_cube(dc, spread):
    """<d^3> of d uniform in [dc - spread, dc]."""
    lo = dc - spread
    return (dc ** 4 - lo ** 4) / (4 * spread) if spread > 0 else dc ** 3


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    scenes = sorted(glob.glob(os.path.join(SRC, "runs", "*.scene")) +
                    glob.glob(os.path.join(SRC, "runs", "validation", "*.scene")))
    names = [os.path.basename(p)[:-6] for p in scenes]
    check(sorted(names) == sorted(EXPECTED), "shipped scenes %s, this test knows %s" % (names, sorted(EXPECTED)))
    for path, name in zip(scenes, names):
        r = subprocess.run([TUMBLER, "init", path, os.path.join(WORK, name)], capture_output=True, text=True)
        check(r.returncode == 0, "%s: init exited %d: %s" % (path, r.returncode, r.stderr))
        m = re.search(r"^N: (\d+) (.*)$", r.stdout, re.M)
        if not m:
            check(False, "%s: no N line in %r" % (name, r.stdout))
            continue
        n = int(m.group(1))
        counts = {k: int(v) for k, v in re.findall(r"(\S+) (\d+)", m.group(2))}
        if name in EXPECTED:
            check((n, counts) == EXPECTED[name], "%s: N %d %s, the documents say %s" % (name, n, counts, EXPECTED[name]))
        ini = configparser.ConfigParser(inline_comment_prefixes=(";", "#"))
        ini.read(path)
        vols = {}
        for sec in ini.sections():
            if sec.startswith("species "):
                c = sec.split()[1]
                d = float(ini[sec]["diameter"])
                spread = float(ini[sec].get("spread", "0.2"))
                vols[c] = (counts.get(c, 0) * mean_cube(d, spread), mean_cube(d, spread))
        big = max(v[1] for v in vols.values())
        lo, hi = min(v[0] for v in vols.values()), max(v[0] for v in vols.values())
        check(hi - lo <= big, "%s: species volumes %s differ by more than one big particle (%g)"
              % (name, {c: round(v[0], 1) for c, v in vols.items()}, big))
    if failures:
        sys.exit(1)
    print("test_shipped_scenes: %d scenes ok" % len(scenes))


if __name__ == "__main__":
    main()
