#!/usr/bin/env python3
"""What the axial bands are made of (docs/validation.md, item 3).

    python3 runs/validation/band_composition.py [--edge E] PROFILES.csv BANDS.csv

PROFILES.csv: `tumbler-analyze profiles RUN --at REV --average N -o NAME`'s
NAME.csv (volume fractions per 1 d slice); BANDS.csv: `tumbler-analyze
bands RUN ... -o NAME`'s NAME.csv (one row per band and sample), of which the
bands of the last sample at or before the profile window's end are used.
For each band prints its volume-weighted composition over its interior (E
slices, default 1, left out at each edge, where the neighbour's particles
mix in; a band too narrow for that keeps all its slices), then the three
things the paper says of three-species bands: how pure the b and s bands
are (the other of the two in them), where m sits (its share inside b
bands, inside s bands, and whether its own bands lie between a b and an s
band), counting the bands at the end plates apart.
"""
import re
import sys

import profile_csv


def window_end(path):
    """The profile window's last revolution, from the CSV's comment line."""
    with open(path) as f:
        for line in f:
            m = re.search(r"revolutions [-0-9.]+\.\.([-0-9.]+)", line)
            if m:
                return float(m.group(1))
    sys.exit(f"band_composition.py: {path}: no 'revolutions A..B' comment line")


def last_bands(path, rev):
    """[(species, z_lo, z_hi)] of the last sample at or before rev (+0.5)."""
    samples = {}
    for row in profile_csv.table(path):
        samples.setdefault(float(row["revolution"]), []).append(
            (row["species"], float(row["z_lo"]), float(row["z_hi"])))
    at = [r for r in samples if r <= rev + 0.5]
    if not at:
        sys.exit(f"band_composition.py: {path}: no band sample at or before revolution {rev:g}")
    last = max(at)
    return last, sorted(samples[last], key=lambda b: b[1])


def composition(rows, species, lo, hi, edge):
    inner = [r for r in rows if r["z_lo"] >= lo + edge and r["z_hi"] <= hi - edge]
    if not inner:
        inner = [r for r in rows if r["z_lo"] >= lo and r["z_hi"] <= hi]
    vol = sum(r["volume"] for r in inner)
    if not vol > 0:        # no whole slice with volume inside the band
        return {c: float("nan") for c in species}, 0.0
    return {c: sum(r["phi_" + c] * r["volume"] for r in inner) / vol for c in species}, vol


def mean_over(items, c):
    items = [(phi, v) for phi, v in items if v > 0]
    vol = sum(v for _, v in items)
    return sum(phi[c] * v for phi, v in items) / vol if vol > 0 else float("nan")


def main():
    args = sys.argv[1:]
    edge = 1
    if len(args) >= 2 and args[0] == "--edge":
        edge = int(args[1])
        args = args[2:]
    if len(args) != 2:
        sys.exit(__doc__.strip().splitlines()[2].strip())
    species, rows = profile_csv.read(args[0], "band_composition.py")
    rev, bands = last_bands(args[1], window_end(args[0]))
    length = max(r["z_hi"] for r in rows)
    print(f"bands at revolution {rev:g}, compositions over revolutions up to {window_end(args[0]):g} "
          f"(band interiors: {edge} d off each edge)")
    by = {"b": [], "s": [], "m": []}
    ends = {"b": [], "s": [], "m": []}
    for k, (c, lo, hi) in enumerate(bands):
        phi, vol = composition(rows, species, lo, hi, edge)
        at_end = lo <= 0 or hi >= length
        (ends if at_end else by).setdefault(c, []).append((phi, vol))
        print(f"  {c} {lo:g}-{hi:g} ({hi - lo:g} d){' end plate' if at_end else ''}: "
              + " ".join(f"phi_{x} {phi[x]:.3f}" for x in species))
    for c, other in (("b", "s"), ("s", "b")):
        if other in species and by.get(c):
            print(f"{c} bands (not at the plates, {len(by[c])}): phi_{c} {mean_over(by[c], c):.3f}, "
                  f"phi_{other} {mean_over(by[c], other):.3f}"
                  + (f"; at the plates ({len(ends[c])}): phi_{c} {mean_over(ends[c], c):.3f}, "
                     f"phi_{other} {mean_over(ends[c], other):.3f}" if ends.get(c) else ""))
    if "m" in species:
        parts = []
        for c in ("b", "s"):
            if by.get(c):
                parts.append(f"inside {c} bands {mean_over(by[c], 'm'):.3f}")
            if ends.get(c):
                parts.append(f"inside {c} bands at the plates {mean_over(ends[c], 'm'):.3f}")
        between = sum(1 for k, (c, lo, hi) in enumerate(bands)
                      if c == "m" and 0 < k < len(bands) - 1 and {bands[k - 1][0], bands[k + 1][0]} == {"b", "s"})
        nm = sum(1 for c, _, _ in bands if c == "m")
        mean_m = sum(r["phi_m"] * r["volume"] for r in rows) / sum(r["volume"] for r in rows)
        print(f"m (drum mean {mean_m:.3f}): " + ", ".join(parts)
              + f"; {between} of {nm} m bands lie between a b and an s band")


if __name__ == "__main__":
    main()
