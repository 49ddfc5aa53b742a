"""The helper scripts behind two documented figures, on inputs with known
answers:

- bench/tile_drum.py (cost against size): copies of a bed laid end to end
  at the bed's length plus 0.5, cut at the new length, particles sunk more
  than 0.399 d into the wall or the plates moved back to that overlap, and a
  scene that tumbler accepts with exactly those particles;
- runs/validation/spread.py (seed-to-seed spread of radial profiles): the
  mean and sample deviation over seeds per slice, volume-weighted region
  means, a species' contrast against the core with its standard error, a
  region without volume refused by file and name;
- runs/validation/axial_index.py (axial segregation): the deviation over
  the slices without the end slices;
- runs/validation/surface_bands.py (band widths at the surface and below):
  views averaged slice by slice, majority runs shorter than --min-width
  dropped, bottom bands paired with the top bands they overlap;
- runs/validation/band_composition.py (what the bands are made of): the
  last band sample within the profile window, volume-weighted interiors,
  bands at the plates apart, m bands between b and s counted;
- runs/validation/band_count.py (coarsening): bands per sample and their
  width per window of revolutions, the plate bands left out.

Environment (set by ctest): TUMBLER, SRC, WORK.
"""
import math
import os
import shutil
import subprocess
import sys

SRC = os.environ.get("SRC", ".")
WORK = os.environ.get("WORK", "/tmp/test_bench_validation_tools")
TUMBLER = os.environ.get("TUMBLER", os.path.join(SRC, "build", "tumbler"))
failures = 0


def check(ok, msg):
    global failures
    if not ok:
        failures += 1
        print("test_bench_validation_tools: FAIL: " + msg, file=sys.stderr)


def run(*cmd):
    return subprocess.run(cmd, capture_output=True, text=True)


def tile_drum():
    d = os.path.join(WORK, "tile")
    os.makedirs(d)
    scene = os.path.join(d, "bed.scene")
    with open(scene, "w") as f:
        f.write("[drum]\nlength = 10\ndiameter = 10\nomega = 0.2\ngravity = 5\n\n"
                "[contact]\nkn = 1000\ngamma_n = 5\nkg = 500\nhistory_reset = 0.1\n\n"
                "[species s]\ndiameter = 1\ngamma_s = 2\nmu = 0.1\n\n"
                "[fill]\nlattice_density = 0.2\nseed = 1\n\n[run]\ndt = auto\nrevolutions = 1\n")
    csv = os.path.join(d, "bed.csv")
    with open(csv, "w") as f:
        f.write("species,d,x,y,z,vx,vy,vz,wx,wy,wz\n")
        f.write("s,1,0,-2,1,0.1,0,0,0,0,0\n")        # inside
        f.write("s,1,0,-4.95,5,0,0,0,0,0,0\n")       # 0.45 d into the wall: moved to 0.399
        f.write("s,1,2,0,0.05,0,0,0,0,0,0\n")        # 0.45 d into the plate z = 0
        f.write("s,1,-2,0,9.95,0,0,0,0,0,0\n")       # 0.45 d into the plate z = 10
    out = os.path.join(d, "long")
    r = run(sys.executable, os.path.join(SRC, "bench", "tile_drum.py"), scene, csv, "25", out)
    check(r.returncode == 0, f"tile_drum.py failed: {r.stderr}")
    if r.returncode:
        return
    rows = [line.strip().split(",") for line in open(os.path.join(out, "particles.csv"))][1:]
    zs = sorted(float(x[4]) for x in rows)
    # tiles at 0, 10.5, 21 (cut at 25: the third tile keeps z <= 24.5)
    want = sorted([1, 5, 0.101, 9.899, 11.5, 15.5, 10.601, 20.399, 22, 21.101])
    check(len(zs) == len(want) and all(abs(a - b) < 1e-9 for a, b in zip(zs, want)),
          f"tiled z {zs}, want {want}")
    wall = [x for x in rows if abs(float(x[2])) < 1e-12 and float(x[3]) < -4]
    check(all(abs(math.hypot(float(x[2]), float(x[3])) - (5 - 0.101)) < 1e-9 for x in wall) and wall,
          "a particle in the wall is not moved back to 0.399 d")
    text = open(os.path.join(out, "drum.scene")).read()
    check("length = 25\n" in text and "lattice_density" not in text and "particles = " in text,
          "the scene is not the bed's with a CSV fill and the new length")
    r = run(TUMBLER, "init", os.path.join(out, "drum.scene"), os.path.join(out, "run"))
    check(r.returncode == 0, f"tumbler refused the tiled drum: {r.stderr}")
    r = run(TUMBLER, "info", os.path.join(out, "run"))
    check("N: 10 " in r.stdout or "N: 10\n" in r.stdout, f"tumbler info: {r.stdout}")


def radial_csv(path, rows):
    with open(path, "w") as f:
        f.write("# synthetic\nu_lo [d],u_hi [d],u_mid [d],phi_b [1],phi_m [1],phi_s [1],volume [d^3]\n")
        for u, b, m, s, v in rows:
            f.write(f"{u - 0.5},{u + 0.5},{u},{b},{m},{s},{v}\n")


def spread():
    a, b = os.path.join(WORK, "a.csv"), os.path.join(WORK, "b.csv")
    radial_csv(a, [(-19.5, 0.5, 0.3, 0.2, 100), (-18.5, 0.4, 0.3, 0.3, 300), (-8.5, 0.2, 0.3, 0.5, 10)])
    radial_csv(b, [(-19.5, 0.3, 0.3, 0.4, 100), (-18.5, 0.4, 0.3, 0.3, 300), (-8.5, 0.2, 0.3, 0.5, 10)])
    r = run(sys.executable, os.path.join(SRC, "runs", "validation", "spread.py"),
            "--regions", "wall:-19.5:-18.5,core:-9:-8", a, b)
    check(r.returncode == 0, f"spread.py failed: {r.stderr}")
    # slice -19.5: b 0.5 and 0.3 -> mean 0.4, sd 0.1414
    check("-19.5, 0.400, 0.141, 0.300, 0.000, 0.300, 0.141" in r.stdout, f"per-slice spread: {r.stdout}")
    # wall of seed a: b (0.5*100 + 0.4*300)/400 = 0.425; seed b: 0.375 -> 0.400 +- 0.035
    check("phi_b 0.400 +- 0.035 (0.425 0.375)" in r.stdout, f"region means: {r.stdout}")
    r = run(sys.executable, os.path.join(SRC, "runs", "validation", "spread.py"),
            "--regions", "wall:-19.5:-18.5,core:-9:-8", "--contrast", "b", a, b)
    # b wall - core: seed a 0.425 - 0.2 = +0.225, seed b 0.375 - 0.2 = +0.175: mean 0.2, sd 0.0354, se 0.025
    check(r.returncode == 0 and "phi_b wall - core: +0.200 +- 0.025 (standard error; per seed +0.225 +0.175)"
          in r.stdout, f"contrast: {r.stdout} {r.stderr}")
    r = run(sys.executable, os.path.join(SRC, "runs", "validation", "spread.py"),
            "--regions", "none:-3:-1", a)
    check(r.returncode != 0 and "a.csv" in r.stderr and "none" in r.stderr,
          f"an empty region is not refused by file and name: {r.stderr}")


def axial_index():
    p = os.path.join(WORK, "p.csv")
    with open(p, "w") as f:
        f.write("z_lo [d],z_hi [d],z_mid [d],phi_b [1],phi_s [1],volume [d^3]\n")
        fr = [0.9, 0.5, 0.6, 0.4, 0.5, 0.1]   # end slices 0.9 and 0.1 left out with --ends 1
        for k, x in enumerate(fr):
            f.write(f"{k},{k + 1},{k + 0.5},{x},{1 - x},100\n")
    r = run(sys.executable, os.path.join(SRC, "runs", "validation", "axial_index.py"), "--ends", "1", p)
    sd = math.sqrt(((0.0) ** 2 + 0.1 ** 2 + 0.1 ** 2 + 0.0) / 3)
    check(r.returncode == 0 and f"b: mean 0.500 sd {sd:.3f} max excess +0.100" in r.stdout,
          f"axial index: {r.stdout} {r.stderr}")


def axial_csv(path, s_share):
    """A render OUT-axial.csv: per slice s has s_share, b and m share the rest."""
    with open(path, "w") as f:
        f.write("# synthetic\nz_lo [d],z_hi [d],z_mid [d],phi_b [1],phi_m [1],phi_s [1],pixels [1]\n")
        for k, x in enumerate(s_share):
            f.write(f"{k},{k + 1},{k + 0.5},{0.6 * (1 - x)},{0.4 * (1 - x)},{x},100\n")


def surface_bands():
    t1, t2, bt = (os.path.join(WORK, n) for n in ("t1.csv", "t2.csv", "bt.csv"))
    # top, averaged: s leads (share > 0.6 (1 - share), i.e. > 0.375) in slices 2-3 only; slice 7 alone
    # leads (one slice: not a band); t1 alone would make 2-4 a band, t2 alone 1-3
    axial_csv(t1, [0.1, 0.1, 0.5, 0.5, 0.5, 0.1, 0.1, 0.6, 0.1, 0.1])
    axial_csv(t2, [0.1, 0.5, 0.5, 0.5, 0.1, 0.1, 0.1, 0.6, 0.1, 0.1])
    # bottom: s leads in 1-4 (4 d) and 7-8 (2 d)
    axial_csv(bt, [0.1, 0.5, 0.5, 0.5, 0.5, 0.1, 0.1, 0.6, 0.6, 0.1])
    r = run(sys.executable, os.path.join(SRC, "runs", "validation", "surface_bands.py"), t1, t2, "--", bt)
    check(r.returncode == 0 and "2 s bands (>= 2 d), total 6 d: 1-5 7-9" in r.stdout
          and "1 s bands (>= 2 d), total 2 d: 2-4" in r.stdout
          and "bottom 1-5 (4 d): top 2-4 (2 d), ratio 0.50" in r.stdout
          and "bottom 7-9 (2 d): top none (0 d), ratio 0.00" in r.stdout
          and "mean 0.25, min 0.00, max 0.50" in r.stdout, f"surface bands: {r.stdout} {r.stderr}")
    r = run(sys.executable, os.path.join(SRC, "runs", "validation", "surface_bands.py"), "--species", "q", t1, "--", bt)
    check(r.returncode != 0 and "no species q" in r.stderr, f"unknown species not refused: {r.stderr}")


def band_composition():
    prof, bands = os.path.join(WORK, "prof.csv"), os.path.join(WORK, "bands.csv")
    # 12 slices: s 0-3 (plate), m 3-5, b 5-9, s 9-12 (plate); slice 6 has twice the volume
    comp = [(0.1, 0.2, 0.7)] * 3 + [(0.3, 0.6, 0.1)] * 2 + [(0.8, 0.1, 0.1), (0.6, 0.3, 0.1), (0.8, 0.1, 0.1),
                                                            (0.5, 0.2, 0.3)] + [(0.1, 0.1, 0.8)] * 3
    with open(prof, "w") as f:
        f.write("# tumbler-analyze profiles: x\n# 10 samples, revolutions 3..12 (steps 1..2); phi\n"
                "z_lo [d],z_hi [d],z_mid [d],phi_b [1],phi_m [1],phi_s [1],volume [d^3]\n")
        for k, (b, m, s_) in enumerate(comp):
            f.write(f"{k},{k + 1},{k + 0.5},{b},{m},{s_},{200 if k == 6 else 100}\n")
    with open(bands, "w") as f:
        f.write("# bands\nrevolution [rev],step [1],band [1],species,z_lo [d],z_hi [d],width [d]\n")
        f.write("12.0,2,1,b,0,12,12\n")                       # the last sample at or before 12: this one
        for c, lo, hi in (("s", 0, 3), ("m", 3, 5), ("b", 5, 9), ("s", 9, 12)):
            f.write(f"12.000007,3,2,{c},{lo},{hi},{hi - lo}\n")
        f.write("13.0,4,1,b,0,12,12\n")                       # after the window: not used
    r = run(sys.executable, os.path.join(SRC, "runs", "validation", "band_composition.py"), prof, bands)
    # b 5-9 interior 6-8 (slices 6, 7; volumes 200, 100): b (0.6*200 + 0.8*100)/300 = 0.667, m 0.233, s 0.1
    check(r.returncode == 0 and "b 5-9 (4 d): phi_b 0.667 phi_m 0.233 phi_s 0.100" in r.stdout
          and "bands at revolution 12" in r.stdout
          and "m 3-5 (2 d): phi_b 0.300 phi_m 0.600 phi_s 0.100" in r.stdout      # too narrow: all slices
          and "s 0-3 (3 d) end plate: phi_b 0.100 phi_m 0.200 phi_s 0.700" in r.stdout
          and "b bands (not at the plates, 1): phi_b 0.667, phi_s 0.100" in r.stdout
          and "1 of 1 m bands lie between a b and an s band" in r.stdout, f"band composition: {r.stdout} {r.stderr}")


def band_count():
    bands = os.path.join(WORK, "count.csv")
    with open(bands, "w") as f:
        f.write("# bands\nrevolution [rev],step [1],band [1],species,z_lo [d],z_hi [d],width [d]\n")
        # samples 1, 2: two inner b bands (4 and 6 d wide) and plate s bands; 3, 4: one inner b 12 wide
        for rev, rows in ((1.000006, [("s", 0, 2), ("b", 2, 6), ("s", 6, 10), ("b", 10, 16), ("s", 16, 20)]),
                          (2.000007, [("s", 0, 2), ("b", 2, 6), ("s", 6, 10), ("b", 10, 16), ("s", 16, 20)]),
                          (3.000003, [("s", 0, 4), ("b", 4, 16), ("s", 16, 20)]),
                          (4.000004, [("s", 0, 4), ("b", 4, 16), ("s", 16, 20)])):
            for c, lo, hi in rows:
                f.write(f"{rev},1,1,{c},{lo},{hi},{hi - lo}\n")
    r = run(sys.executable, os.path.join(SRC, "runs", "validation", "band_count.py"), "--window", "2", bands)
    check(r.returncode == 0 and "rev 1-2 (2 samples): b 2.0 x 5.0, s 1.0 x 4.0" in r.stdout
          and "rev 3-4 (2 samples): b 1.0 x 12.0, s 0.0 x 0.0" in r.stdout, f"band count: {r.stdout} {r.stderr}")


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    tile_drum()
    spread()
    axial_index()
    surface_bands()
    band_composition()
    band_count()
    if failures:
        sys.exit(1)
    print("test_bench_validation_tools: ok")


if __name__ == "__main__":
    main()
