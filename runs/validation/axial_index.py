#!/usr/bin/env python3
"""How axially segregated a run is, from its axial profiles (docs/validation.md, item 2).

    python3 runs/validation/axial_index.py [--ends E] PROFILE.csv ...

Each CSV is `tumbler-analyze profiles RUN --at REV --average N -o NAME`'s
NAME.csv (volume fractions per 1 d slice normal to the axis). For each file
prints, per species, the standard deviation of its volume fraction over the
slices, leaving out E slices (default 3) at each end plate (the plates
order the particles next to them whatever the bulk does), and the largest
excess over the species' mean. A well-mixed drum keeps the deviation at the
level set by the finite number of particles per slice and the averaging
window; axial bands raise it several times over.
"""
import math
import sys

import profile_csv


def read(path):
    return profile_csv.read(path, "axial_index.py")


def main():
    args = sys.argv[1:]
    ends = 3
    if len(args) >= 2 and args[0] == "--ends":
        ends = int(args[1])
        args = args[2:]
    if not args:
        sys.exit(__doc__.strip().splitlines()[2].strip())
    for path in args:
        species, rows = read(path)
        inner = rows[ends:len(rows) - ends] if len(rows) > 2 * ends else rows
        out = []
        for c in species:
            xs = [r["phi_" + c] for r in inner]
            m = sum(xs) / len(xs)
            sd = math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1))
            out.append(f"{c}: mean {m:.3f} sd {sd:.3f} max excess {max(xs) - m:+.3f}")
        print(f"{path}: {len(inner)} slices; " + "; ".join(out))


if __name__ == "__main__":
    main()
