#!/usr/bin/env python3
"""Seed-to-seed spread of the radial profiles (docs/validation.md, item 1).

    python3 runs/validation/spread.py [--regions NAME:LO:HI,...] [--contrast X] SEED1.csv SEED2.csv ...

Each CSV is `tumbler-analyze radial ... -o NAME`'s NAME.csv (slices parallel
to the free surface, u from the axis along the surface normal). Prints, per
slice, the mean and the sample standard deviation over the seeds of each
species' volume fraction, then the same for three regions: against the wall
(u -19.5 to -17.5), the core (-10.5 to -6.5) and under the free surface
(-2.5 to -0.5), the slices' fractions averaged with their volumes as
weights, per seed and over the seeds. Those regions are the D = 40, rho = 0.4
drum's; --regions gives others (slice midpoints LO to HI), e.g. for run A's
cross-section (D = 30, rho = 0.25, the bed from u = -15 to -4):
wall:-14.5:-12.5,core:-9.5:-7.5,surface:-5.5:-4.5
--contrast X adds, per region other than the core (the region with "core"
in its name), species X's excess over the core per seed, and its mean with
the standard error of the mean over the seeds (sd / sqrt(seeds)): how far
a preference for that region stands out of the seed-to-seed scatter.
"""
import math
import sys

import profile_csv

REGIONS = [("against the wall", -19.5, -17.5), ("the core", -10.5, -6.5),
           ("under the free surface", -2.5, -0.5)]


def read(path):
    return profile_csv.read(path, "spread.py")


def mean_sd(xs):
    m = sum(xs) / len(xs)
    sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1)) if len(xs) > 1 else 0.0
    return m, sd


def main():
    args = sys.argv[1:]
    regions, contrast = REGIONS, None
    while len(args) >= 2 and args[0] in ("--regions", "--contrast"):
        if args[0] == "--contrast":
            contrast = args[1]
        else:
            try:
                regions = [(n, float(lo), float(hi)) for n, lo, hi in (r.split(":") for r in args[1].split(","))]
            except ValueError:
                sys.exit(f"spread.py: --regions wants NAME:LO:HI,..., got {args[1]}")
        args = args[2:]
    if not args:
        sys.exit(__doc__.strip().splitlines()[2].strip())
    runs = [read(p) for p in args]
    species = runs[0][0]
    print(f"{len(runs)} seeds: " + ", ".join(args))
    print("u_mid, " + ", ".join(f"phi_{c} mean, sd" for c in species))
    mids = sorted({r["u_mid"] for _, rows in runs for r in rows})
    for u in mids:
        cells = []
        for c in species:
            xs = [r["phi_" + c] for _, rows in runs for r in rows if r["u_mid"] == u and r["volume"] > 0]
            if len(xs) < len(runs):
                break
            m, sd = mean_sd(xs)
            cells.append(f"{m:.3f}, {sd:.3f}")
        if len(cells) == len(species):
            print(f"{u:g}, " + ", ".join(cells))
    print()
    by_region = {}
    for name, lo, hi in regions:
        per_seed = []
        for path, (_, rows) in zip(args, runs):
            sel = [r for r in rows if lo <= r["u_mid"] <= hi]
            vol = sum(r["volume"] for r in sel)
            if vol <= 0:
                sys.exit(f"spread.py: {path}: no volume in the region {name} (u {lo:g} to {hi:g})")
            per_seed.append({c: sum(r["phi_" + c] * r["volume"] for r in sel) / vol for c in species})
        text = []
        for c in species:
            xs = [p[c] for p in per_seed]
            m, sd = mean_sd(xs)
            text.append(f"phi_{c} {m:.3f} +- {sd:.3f} (" + " ".join(f"{x:.3f}" for x in xs) + ")")
        print(f"{name} (u {lo:g} to {hi:g}): " + "; ".join(text))
        by_region[name] = per_seed
    if contrast is not None:
        core = [n for n in by_region if "core" in n]
        if contrast not in species or not core:
            sys.exit(f"spread.py: --contrast {contrast}: needs that species ({', '.join(species)}) "
                     f"and a region named *core*")
        for name, per_seed in by_region.items():
            if name == core[0]:
                continue
            d = [p[contrast] - q[contrast] for p, q in zip(per_seed, by_region[core[0]])]
            m, sd = mean_sd(d)
            se = f"+- {sd / math.sqrt(len(d)):.3f} (standard error; " if len(d) > 1 else "(one seed: no error; "
            print(f"phi_{contrast} {name} - {core[0]}: {m:+.3f} {se}per seed " + " ".join(f"{x:+.3f}" for x in d) + ")")


if __name__ == "__main__":
    main()
