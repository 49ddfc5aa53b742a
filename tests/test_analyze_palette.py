"""One species palette for plots and renders (analysis/palette.h).

A frames-only file with one big sphere per species, b at z = 4, m at 10,
s at 16, in a drum of D = 10, L = 20 (so spacetime computes its profiles
from the frames: each sphere's slices have it as the majority):
- the space-time plot's cell of each sphere's slice has exactly Okabe &
  Ito's colour for its species (b vermillion, m bluish green, s blue, as
  written out in analyze_common, not read from the header), and the three
  differ;
- the default render from above (`--view top`, no --colours) shows at each
  sphere's centre the documented shading (docs/analysis.md) of the colour
  the plot gave that species: plot and render agree pixel for pixel;
- `--colours palette` is the same image as the default, byte for byte.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import analyze_common as ac  # noqa: E402
from analyze_common import NAMES, PALETTE, WORK, analyze, check, read_png, write_frames  # noqa: E402


def shaded(base, dx=0.0, dy=0.0):
    """docs/analysis.md's shading at image offset (dx, dy) radii from a
    sphere's centre (rows downward)."""
    lx, ly, lz = -0.40, 0.50, 0.768
    n = math.sqrt(lx * lx + ly * ly + lz * lz)
    lx, ly, lz = lx / n, ly / n, lz / n
    m = math.sqrt(lx * lx + ly * ly + (lz + 1) ** 2)
    hx, hy, hz = lx / m, ly / m, (lz + 1) / m
    nx, ny, nz = dx, -dy, math.sqrt(1 - dx * dx - dy * dy)
    shade = 0.30 + 0.70 * max(0.0, nx * lx + ny * ly + nz * lz)
    hi = 255 * 0.35 * max(0.0, nx * hx + ny * hy + nz * hz) ** 40
    return tuple(min(255, round(c * shade + hi)) for c in base)


def main():
    os.makedirs(WORK, exist_ok=True)
    L, D, zs = 20.0, 10.0, {"b": 4.0, "m": 10.0, "s": 16.0}
    frame = [(0.0, -3.0, zs[n]) for n in NAMES]
    path = os.path.join(WORK, "three.h5")
    write_frames(path, [frame, frame], [0, 1, 2], [2.0, 2.0, 2.0], D / 2, L)

    out = os.path.join(WORK, "st")
    analyze("spacetime", path, "-o", out)
    w, h, px = read_png(out + ".png")
    plot = {}
    T = 2
    for n in NAMES:
        k = int(zs[n])   # the slice [k, k + 1) holds the sphere's centre
        x = int((0.10 + 0.72 * (0 + 0.5) / T) * w)
        y = int((1 - (0.14 + 0.76 * (k + 0.5) / L)) * h)
        plot[n] = px[y][x]
        check(plot[n] == PALETTE[n], "spacetime cell of %s (slice %d) is %s, Okabe-Ito %s" % (n, k, plot[n], PALETTE[n]))
    check(len(set(plot.values())) == 3, "the species' plot colours are not distinct: %s" % plot)

    out = os.path.join(WORK, "top")
    analyze("render", path, "--at", 1, "--view", "top", "-o", out)
    w, h, px = read_png(out + ".png")
    scale = 60   # pixels per d: 1200 / L capped at 60 (docs/analysis.md)
    for n in NAMES:
        cx, cy = 10 + zs[n] * scale, 10 + D * scale - (0 + D / 2) * scale
        x, y = int(cx), int(cy)
        want = shaded(plot[n], (x + 0.5 - cx) / scale, (y + 0.5 - cy) / scale)
        got = px[y][x]
        check(all(abs(a - b) <= 1 for a, b in zip(got, want)),
              "render's %s centre %s, the shading of the plot's %s is %s" % (n, got, plot[n], want))

    out2 = os.path.join(WORK, "top_palette")
    analyze("render", path, "--at", 1, "--view", "top", "--colours", "palette", "-o", out2)
    check(open(out + ".png", "rb").read() == open(out2 + ".png", "rb").read(), "--colours palette is not the default")
    print("test_analyze_palette: %d checks passed" % ac.checks)


if __name__ == "__main__":
    main()
