#!/usr/bin/env python3
"""Writes the particle files of the stress matrix (run from this folder:
python3 make_csv.py). Deterministic: the files are committed, this says how
they were made. Columns: species,d,x,y,z,vx,vy,vz,wx,wy,wz (docs/scene.md)."""
import math
import random

D_S = 2 ** (1 / 6)


def write(name, rows, comment):
    with open(name, "w") as f:
        f.write(f"# {comment}\n")
        f.write("species,d,x,y,z,vx,vy,vz,wx,wy,wz\n")
        for r in rows:
            f.write(",".join(r[:1] + [repr(round(v, 12)) for v in r[1:]]) + "\n")


def area_below(h, R):
    """Area of the circle of radius R below the chord y = h."""
    return R * R * math.acos(-h / R) + h * math.sqrt(R * R - h * h)


def fill90():
    """D = 10, L = 4: fcc sites (nearest neighbours d_max apart, so no two
    particles overlap) below the chord that leaves 90% of the circle."""
    R, L, dmax = 5.0, 4.0, D_S
    lo, hi = -R, R
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if area_below(mid, R) < 0.9 * math.pi * R * R else (lo, mid)
    h = 0.5 * (lo + hi)
    a = dmax * math.sqrt(2.0)
    basis = [(0, 0, 0), (0.5, 0.5, 0), (0.5, 0, 0.5), (0, 0.5, 0.5)]
    rng = random.Random(90)
    rows = []
    n = int(2 * R / a) + 2
    for k in range(n):
        for j in range(-n, n):
            for i in range(-n, n):
                for b in basis:
                    x, y, z = (i + b[0]) * a, (j + b[1]) * a, (k + b[2]) * a + 0.5 * dmax
                    if math.hypot(x, y) + 0.5 * dmax <= R and y <= h and z + 0.5 * dmax <= L:
                        d = dmax - 0.2 * rng.random()
                        rows.append(["s", d, x, y, z, 0, 0, 0, 0, 0, 0])
    rows.sort(key=lambda r: (r[4], r[3], r[2]))
    write("fill90.csv", rows, f"fcc bed up to y = {h:.6f}: 90% of the D = 10 circle, {len(rows)} particles")


def ratio10():
    """D = 12, L = 8: two big spheres (d = 5) above a bed of small ones
    (d = 0.5, a cubic grid 0.55 apart): size ratio 10."""
    R, L, db, ds = 6.0, 8.0, 5.0, 0.5
    bigs = [(-2.6, -1.0, 4.0), (2.6, -1.0, 4.0)]
    rows = [["b", db, x, y, z, 0, 0, 0, 0, 0, 0] for x, y, z in bigs]
    g = 0.55
    n = int(R / g) + 1
    for k in range(int(L / g) + 1):
        for j in range(-n, n + 1):
            for i in range(-n, n + 1):
                x, y, z = i * g, j * g, 0.3 + k * g
                if (y < -4.2 and math.hypot(x, y) + 0.5 * ds + 0.01 <= R and z + 0.3 <= L and
                        all(math.dist((x, y, z), c) > 0.5 * (db + ds) + 0.05 for c in bigs)):
                    rows.append(["s", ds, x, y, z, 0, 0, 0, 0, 0, 0])
    write("ratio10.csv", rows, f"2 big (d = 5) and {len(rows) - 2} small (d = 0.5) spheres")


def single():
    write("single.csv", [["s", D_S, 0.0, -2.0, 5.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0]],
          "one particle, moving sideways above the bottom of the D = 12 drum")


def coincident():
    write("coincident.csv", [["s", D_S, 0.0, -3.0, 5.0, 0, 0, 0, 0, 0, 0],
                             ["s", D_S, 0.0, -3.0, 5.0, 0, 0, 0, 0, 0, 0],
                             ["s", D_S, 2.0, -3.0, 5.0, 0, 0, 0, 0, 0, 0]],
          "two particles at the same place: refused")


fill90()
ratio10()
single()
coincident()
