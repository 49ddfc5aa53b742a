#!/usr/bin/env python3
"""How the band pattern coarsens (docs/validation.md, item 4).

    python3 runs/validation/band_count.py [--window N] BANDS.csv

BANDS.csv: `tumbler-analyze bands RUN ... -o NAME`'s NAME.csv (one row per
band and sample). Per window of N revolutions (default 10: samples 1-10,
11-20, ...), prints the mean number of bands of each species per sample and
their mean width, leaving out the bands that touch an end plate: a
coarsening pattern has fewer, wider bands window after window; the
per-sample count alone flickers with every short-lived band.
"""
import math
import sys

import profile_csv


def main():
    args = sys.argv[1:]
    window = 10.0
    if len(args) >= 2 and args[0] == "--window":
        window = float(args[1])
        args = args[2:]
    if len(args) != 1 or not window > 0:
        sys.exit(__doc__.strip().splitlines()[2].strip())
    rows = profile_csv.table(args[0])
    if not rows:
        sys.exit(f"band_count.py: {args[0]}: no bands")
    length = max(float(r["z_hi"]) for r in rows)
    species = sorted({r["species"] for r in rows})
    samples = {}
    for r in rows:
        samples.setdefault(float(r["revolution"]), []).append(r)
    windows = {}
    for rev, bands in samples.items():
        # a sample "at revolution k" is taken a fraction of a step after k periods
        windows.setdefault(max(0, math.floor((round(rev) - 1) / window)), []).append(bands)
    print(f"per {window:g}-revolution window: mean bands per sample (not touching a plate) and mean width [d]")
    for k in sorted(windows):
        per = windows[k]
        cells = []
        for c in species:
            inner = [b for bands in per for b in bands
                     if b["species"] == c and float(b["z_lo"]) > 0 and float(b["z_hi"]) < length]
            width = sum(float(b["width"]) for b in inner) / len(inner) if inner else 0.0
            cells.append(f"{c} {len(inner) / len(per):.1f} x {width:.1f}")
        print(f"  rev {k * window + 1:g}-{(k + 1) * window:g} ({len(per)} samples): " + ", ".join(cells))


if __name__ == "__main__":
    main()
