#!/usr/bin/env python3
"""Longer drums from one settled bed, for the cost-against-size benchmark.

    tile_drum.py SCENE STATE_CSV LENGTH OUTDIR

SCENE is the settled run's scene, STATE_CSV its state (`tumbler export
--csv`). Writes OUTDIR/drum.scene (SCENE with [drum] length = LENGTH and a
[fill] that reads OUTDIR/particles.csv) and OUTDIR/particles.csv: copies of
the bed laid end to end along the axis, each shifted by the bed's length
plus a gap, cut at LENGTH. Settling a 200 000-particle drum from a lattice
would take longer than the benchmark; a tiled settled bed is the same local
packing and flow at once (the copies meet where the end plates were: a thin
looser layer every tile, which a few hundred steps close).
"""
import math
import os
import re
import sys

GAP = 0.5  # between copies: the bed's particles overlap its plates by < 0.25
WALL_OVERLAP = 0.399  # of d: a CSV fill refuses more than 0.4 (docs/scene.md)


def read_scene_length(text):
    m = re.search(r"^\s*length\s*=\s*([0-9.eE+-]+)", text, re.M)
    if not m:
        sys.exit("tile_drum.py: the scene has no [drum] length")
    return float(m.group(1))


def rewrite_scene(text, length, csv_path):
    """The scene with a new length and a CSV fill (its other keys kept)."""
    out, section = [], None
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("["):
            section = s
            out.append(line)
            if section == "[fill]":
                out.append(f"particles = {csv_path}")
                out.append("seed = 1")
            continue
        if section == "[fill]" and s and not s.startswith(("#", ";")):
            continue  # the lattice keys: replaced by the file
        if section == "[drum]" and re.match(r"length\s*=", s):
            out.append(f"length = {length:.17g}")
            continue
        out.append(line)
    return "\n".join(out) + "\n"


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__.strip().splitlines()[2].strip())
    scene_path, csv_in, length, outdir = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4]
    with open(scene_path) as f:
        text = f.read()
    tile = read_scene_length(text) + GAP
    m = re.search(r"^\s*diameter\s*=\s*([0-9.eE+-]+)", text[text.index("[drum]"):], re.M)
    radius = 0.5 * float(m.group(1))
    with open(csv_in) as f:
        header = f.readline()
        rows = [line.rstrip("\n").split(",") for line in f if line.strip()]
    os.makedirs(outdir, exist_ok=True)
    csv_out = os.path.abspath(os.path.join(outdir, "particles.csv"))
    # the soft walls let a settled bed sink into them by up to ~0.3 d; such a
    # particle is moved inward to the overlap a CSV fill accepts (the wall
    # pushes it back within a few steps)
    moved = 0
    bed = tile - GAP
    for r in rows:
        d, x, y, z = float(r[1]), float(r[2]), float(r[3]), float(r[4])
        rho = math.hypot(x, y)
        limit = radius + (WALL_OVERLAP - 0.5) * d
        zlo, zhi = (0.5 - WALL_OVERLAP) * d, bed - (0.5 - WALL_OVERLAP) * d
        if rho > limit or z < zlo or z > zhi:
            if rho > limit:
                r[2], r[3] = repr(x * limit / rho), repr(y * limit / rho)
            r[4] = repr(min(max(z, zlo), zhi))
            moved += 1
    n = 0
    with open(csv_out, "w") as f:
        f.write(header)
        for t in range(int(math.ceil(length / tile)) + 1):
            for r in rows:
                d, z = float(r[1]), float(r[4]) + t * tile
                if z + 0.5 * d > length:
                    continue
                f.write(",".join(r[:4] + [repr(z)] + r[5:]) + "\n")
                n += 1
    with open(os.path.join(outdir, "drum.scene"), "w") as f:
        f.write(rewrite_scene(text, length, csv_out))
    print(f"{outdir}: L = {length:g}, N = {n} ({moved} of the bed's {len(rows)} moved off the wall)")


if __name__ == "__main__":
    main()
