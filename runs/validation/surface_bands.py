#!/usr/bin/env python3
"""Band widths at the upper free surface against below it (docs/validation.md, item 5).

    python3 runs/validation/surface_bands.py [--species X] [--min-width W] TOP.csv ... -- BOTTOM.csv ...

Each CSV is the OUT-axial.csv that `tumbler-analyze render RUN --at REV
--view top` (or `--view bottom`) writes: the composition the camera sees
per 1 d of the axis. The files before `--` (the top views) are averaged
slice by slice, so are those after it (the bottom views): several frames a
revolution apart smooth out the particle-scale noise. In each average a
band of X (default s) is a run of slices where X owns the largest share;
runs shorter than W slices (default 2) are not bands. Prints both band
lists, then pairs each bottom band with the top bands that overlap it:
the paper's "s bands narrower at the upper free surface" means the top
widths come out smaller.
"""
import sys

import profile_csv


def average(paths):
    """(species, (z_lo, z_hi) per slice, per-species mean share per slice)."""
    species, mean, slices = None, None, None
    for path in paths:
        names, rows = profile_csv.read(path, "surface_bands.py")
        z = [(r["z_lo"], r["z_hi"]) for r in rows]
        if species is None:
            species, slices = names, z
            mean = {c: [0.0] * len(rows) for c in names}
        elif names != species or z != slices:
            sys.exit(f"surface_bands.py: {path}: other slices or species than {paths[0]}")
        for c in names:
            for k, r in enumerate(rows):
                mean[c][k] += r["phi_" + c] / len(paths)
    return species, slices, mean


def bands(species, slices, mean, x, min_width):
    """[(z_lo, z_hi)] of the runs of slices where x has the largest share."""
    out, start = [], None
    for k in range(len(slices) + 1):
        top = k < len(slices) and mean[x][k] > 0 and all(mean[x][k] >= mean[c][k] for c in species)
        if top and start is None:
            start = k
        if not top and start is not None:
            if k - start >= min_width:
                out.append((slices[start][0], slices[k - 1][1]))
            start = None
    return out


def main():
    args = sys.argv[1:]
    x, min_width = "s", 2
    while args and args[0] in ("--species", "--min-width"):
        if len(args) < 2:
            sys.exit(__doc__.strip().splitlines()[2].strip())
        if args[0] == "--species":
            x = args[1]
        else:
            min_width = int(args[1])
        args = args[2:]
    if "--" not in args or args.index("--") == 0 or args[-1] == "--":
        sys.exit(__doc__.strip().splitlines()[2].strip())
    cut = args.index("--")
    views = {}
    for name, paths in (("top", args[:cut]), ("bottom", args[cut + 1:])):
        species, slices, mean = average(paths)
        if x not in species:
            sys.exit(f"surface_bands.py: {paths[0]}: no species {x} (has {', '.join(species)})")
        views[name] = bands(species, slices, mean, x, min_width)
        share = sum(mean[x]) / len(slices)
        listed = " ".join(f"{a:g}-{b:g}" for a, b in views[name]) or "none"
        print(f"{name} ({len(paths)} frames): {x} share {share:.3f}; {len(views[name])} {x} bands "
              f"(>= {min_width} d), total {sum(b - a for a, b in views[name]):g} d: {listed}")
    ratios = []
    for a, b in views["bottom"]:
        over = [(c, d) for c, d in views["top"] if c < b and d > a]
        w_top = sum(d - c for c, d in over)
        ratios.append(w_top / (b - a))
        print(f"  bottom {a:g}-{b:g} ({b - a:g} d): top {' '.join(f'{c:g}-{d:g}' for c, d in over) or 'none'}"
              f" ({w_top:g} d), ratio {w_top / (b - a):.2f}")
    if ratios:
        print(f"top/bottom width ratio over {len(ratios)} bottom bands: mean {sum(ratios) / len(ratios):.2f}, "
              f"min {min(ratios):.2f}, max {max(ratios):.2f}")


if __name__ == "__main__":
    main()
