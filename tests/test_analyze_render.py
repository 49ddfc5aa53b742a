"""tumbler-analyze render on a synthetic frame with known answers.

Three unit-size-scaled spheres in a drum of D = 10, L = 20 (1200 pixels along
the drum: 60 pixels per d; 480 across a cross-section: 48 per d):
- P (b, d = 2) at (0, -1, 5) and Q (s, d = 2) at (0, -3, 5.5): seen from
  above P is nearer and hides Q where they overlap, from below Q hides P
  (P is drawn first, Q second: both drawing orders are tested);
- R (m, d = 1.5) at (2, -2, 12), alone.
The PNG is decoded here: its size; the colour at a sphere's centre equals the
documented shading (docs/analysis.md) of its species' colour; at Q's centre
from above one sees P. The CSV counts are checked; bad input exits 2 (or 1
for bad usage), never a crash.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from analyze_common import PALETTE, analyze, check, fail, read_csv, read_png, write_frames, WORK, np  # noqa: E402

RGB = {"b": (255, 0, 0), "m": (0, 255, 0), "s": (0, 0, 255)}
PAPER = {"b": (184, 115, 51), "m": (192, 192, 200), "s": (230, 180, 40)}
BG = (24, 24, 28)


def shaded(base, dx=0.0, dy=0.0):
    """The documented shading (render.h, docs/analysis.md) at the point of a
    sphere whose image offset from the centre is (dx, dy) radii (image rows
    downward): normal (dx, -dy, sqrt(1 - dx^2 - dy^2))."""
    lx, ly, lz = -0.40, 0.50, 0.768
    n = math.sqrt(lx * lx + ly * ly + lz * lz)
    lx, ly, lz = lx / n, ly / n, lz / n
    m = math.sqrt(lx * lx + ly * ly + (lz + 1) ** 2)
    hx, hy, hz = lx / m, ly / m, (lz + 1) / m
    nx, ny, nz = dx, -dy, math.sqrt(1 - dx * dx - dy * dy)
    shade = 0.30 + 0.70 * max(0.0, nx * lx + ny * ly + nz * lz)
    hi = 255 * 0.35 * max(0.0, nx * hx + ny * hy + nz * hz) ** 40
    return tuple(min(255, round(c * shade + hi)) for c in base)


def centre_colour(base, px_centre=None, pixel=None, radius_px=None):
    """At the pixel holding a sphere's centre: the shading at that pixel's
    own centre (half a pixel off the sphere's centre at most)."""
    if px_centre is None:
        return shaded(base)
    return shaded(base, (pixel[0] + 0.5 - px_centre[0]) / radius_px, (pixel[1] + 0.5 - px_centre[1]) / radius_px)


def near(got, want, tol=1):
    return all(abs(a - b) <= tol for a, b in zip(got, want))


def top_pixel(z, x):
    return int(10 + z * 60), int(10 + 600 - (x + 5) * 60)


def bottom_pixel(z, x):
    return int(10 + z * 60), int(10 + 600 - (-x + 5) * 60)


def check_centre(px, cx, cy, base, radius_px, what):
    """The pixel holding the image point (cx, cy), a sphere's centre."""
    x, y = int(cx), int(cy)
    want = centre_colour(base, (cx, cy), (x, y), radius_px)
    check(near(px[y][x], want), "%s: pixel (%d,%d) is %s, want %s" % (what, x, y, px[y][x], want))


def check_axial(path, covered, pure, what):
    """render's OUT-axial.csv: one row per 1 d of the axis (L = 20), the
    shares summing to one where anything is seen, every covered pixel in
    exactly one slice; slices where one species alone is seen (pure: slice
    -> species) have share 1; slice 0..3 and 14..19 see nothing."""
    comments, head, rows = read_csv(path)
    check(head == ["z_lo [d]", "z_hi [d]", "z_mid [d]", "phi_b [1]", "phi_m [1]", "phi_s [1]", "pixels [1]"],
          "%s axial CSV header %s" % (what, head))
    check(len(rows) == 20 and [float(r[0]) for r in rows] == list(range(20)), "%s: 20 slices: %s" % (what, rows))
    check(sum(int(r[6]) for r in rows) == covered, "%s: slice pixels sum to the covered pixels %d" % (what, covered))
    col = {"b": 3, "m": 4, "s": 5}
    for k, r in enumerate(rows):
        tot = sum(float(x) for x in r[3:6])
        if int(r[6]):
            check(abs(tot - 1) < 1e-5, "%s slice %d: shares sum to %g" % (what, k, tot))
        if k in pure:
            check(float(r[col[pure[k]]]) == 1.0, "%s slice %d: only %s seen: %s" % (what, k, pure[k], r))
        if k < 4 or k >= 14:
            check(int(r[6]) == 0, "%s slice %d: nothing there, yet %s pixels" % (what, k, r[6]))
    return [[float(x) for x in r] for r in rows]


def main():
    pos = [[(0, -1, 5), (0, -3, 5.5), (2, -2, 12)]]
    species = [0, 2, 1]
    diam = [2.0, 2.0, 1.5]
    path = os.path.join(WORK, "three.h5")
    write_frames(path, pos, species, diam, 5.0, 20.0)

    out = os.path.join(WORK, "top")
    r = analyze("render", path, "--at", 1, "--view", "top", "--colours", "rgb", "-o", out)
    check("wrote %s.png" % out in r.stdout and "wrote %s.csv" % out in r.stdout, "wrote lines: %r" % r.stdout)
    w, h, px = read_png(out + ".png")
    check((w, h) == (1220, 668), "top view size %dx%d, expected 1220x668 (600 + 2 x 10 margin + the 48-pixel z ruler)" % (w, h))
    check_centre(px, 10 + 5 * 60, 10 + 600 - 5 * 60, RGB["b"], 60, "P's centre from above")
    x, y = top_pixel(5.5, 0)                 # Q's centre: hidden by P
    check(px[y][x][0] > 100 and px[y][x][2] < 40, "from above, P should hide Q's centre: %s" % (px[y][x],))
    check_centre(px, 10 + 12 * 60, 10 + 600 - 7 * 60, RGB["m"], 45, "R's centre from above")
    x, y = top_pixel(16, 0)
    check(px[y][x] == BG, "empty drum from above is background: %s" % (px[y][x],))
    comments, head, rows = read_csv(out + ".csv")
    check(head == ["panel", "z_lo [d]", "z_hi [d]", "species", "drawn [1]", "visible [1]", "pixels [1]",
                   "pixel_fraction [1]"], "render CSV header %s" % head)
    by = {row[3]: row for row in rows}
    check(sorted(by) == ["b", "m", "s"] and all(by[c][4] == "1" and by[c][5] == "1" for c in by),
          "each species drawn once and visible: %s" % rows)
    area_p = math.pi * 60 ** 2
    check(abs(int(by["b"][6]) - area_p) < 0.01 * area_p, "P owns its whole disk: %s pixels, disk %.0f"
          % (by["b"][6], area_p))
    check(int(by["s"][6]) < 0.5 * area_p, "Q mostly hidden: %s pixels" % by["s"][6])
    check(abs(sum(float(row[7]) for row in rows) - 1) < 1e-5, "pixel fractions sum to one")
    check_axial(out + "-axial.csv", sum(int(row[6]) for row in rows), {4: "b", 6: "s", 11: "m", 12: "m"}, "top")

    out = os.path.join(WORK, "bottom")
    analyze("render", path, "--at", 1, "--view", "bottom", "--colours", "rgb", "-o", out)
    comments, head, rows = read_csv(out + ".csv")
    # from below Q (s, z 4.5..6.5) hides P's middle: slice 5 is mostly s
    ax = check_axial(out + "-axial.csv", sum(int(row[6]) for row in rows), {6: "s", 11: "m"}, "bottom")
    check(ax[5][5] > 0.5 > ax[5][3], "bottom view, slice 5: Q seen more than P: %s" % (ax[5],))
    w, h, px = read_png(out + ".png")
    check_centre(px, 10 + 5.5 * 60, 10 + 600 - 5 * 60, RGB["s"], 60, "Q's centre from below")
    x, y = bottom_pixel(5, 0)
    check(px[y][x][2] > 100 and px[y][x][0] < 40, "from below, Q should hide P's centre: %s" % (px[y][x],))
    # x = 2 is below the axis line in a view from below (v = -x)
    check_centre(px, 10 + 12 * 60, 10 + 600 - 3 * 60, RGB["m"], 45, "R's centre from below")

    out = os.path.join(WORK, "only_s")
    analyze("render", path, "--at", 1, "--view", "species:s", "-o", out)      # default: the palette
    w, h, px = read_png(out + ".png")
    check_centre(px, 10 + 5.5 * 60, 10 + 600 - 5 * 60, PALETTE["s"], 60, "species:s alone: Q's centre, the palette's blue")
    x, y = top_pixel(12, 2)
    check(px[y][x] == BG, "species:s does not draw m: %s" % (px[y][x],))
    comments, head, rows = read_csv(out + ".csv")
    check([row[4] for row in rows] == ["0", "0", "1"], "species:s drawn counts %s" % rows)

    out = os.path.join(WORK, "slices")
    analyze("render", path, "--at", 1, "--view", "slices:5,12", "--colours", "paper", "-o", out)
    check(not os.path.exists(out + "-axial.csv"), "slices views write no axial composition")
    w, h, px = read_png(out + ".png")
    check((w, h) == (1000, 500), "two slice panels: %dx%d, expected 1000x500" % (w, h))
    # panel 0: slab z in [4, 6) holds P and Q; seen along the axis u = x, v = y
    for (x_, y_, c) in [(0, -1, "b"), (0, -3, "s")]:
        cx, cy = 10 + (x_ + 5) * 48, 10 + 480 - (y_ + 5) * 48
        x, y = int(cx), int(cy)
        check(near(px[y][x], centre_colour(PAPER[c], (cx, cy), (x, y), 48)), "slice z=5: %s centre %s, want %s"
              % (c, px[y][x], centre_colour(PAPER[c])))
    cx, cy = 500 + 10 + (2 + 5) * 48, 10 + 480 - (-2 + 5) * 48
    x, y = int(cx), int(cy)
    check(near(px[y][x], centre_colour(PAPER["m"], (cx, cy), (x, y), 36)), "slice z=12: R's centre %s" % (px[y][x],))
    comments, head, rows = read_csv(out + ".csv")
    got = {(row[0], row[3]): row[4] for row in rows}
    check(got[("z=5", "b")] == "1" and got[("z=5", "s")] == "1" and got[("z=5", "m")] == "0"
          and got[("z=12", "m")] == "1" and got[("z=12", "b")] == "0", "slice drawn counts %s" % got)

    # bad input and usage
    r = analyze("render", path, "--at", 1, "--view", "species:q", "-o", out, status=2)
    check("no species q" in r.stderr, "unknown species: %r" % r.stderr)
    r = analyze("render", path, "--at", 1, "--view", "slices:50", "-o", out, status=2)
    check("outside the drum" in r.stderr, "slice outside: %r" % r.stderr)
    r = analyze("render", path, "--at", 0.5, "--view", "top", "-o", out, status=2)
    check("no frame at or before" in r.stderr, "before the first frame: %r" % r.stderr)
    nodiam = os.path.join(WORK, "nodiam.h5")
    write_frames(nodiam, pos, species, None, 5.0, 20.0)
    r = analyze("render", nodiam, "--at", 1, "--view", "top", "-o", out, status=2)
    check("particles/all/diameter" in r.stderr, "missing diameter: %r" % r.stderr)
    flat = os.path.join(WORK, "flat.h5")
    write_frames(flat, pos, species, diam, 5.0, 20.0, shape3=False)
    r = analyze("render", flat, "--at", 1, "--view", "top", "-o", out, status=2)
    check("T x N x 3" in r.stderr, "wrong shape: %r" % r.stderr)
    empty = os.path.join(WORK, "empty.h5")
    write_frames(empty, np.zeros((0, 3, 3)), species, diam, 5.0, 20.0)
    r = analyze("render", empty, "--at", 1, "--view", "top", "-o", out, status=2)
    check("needs frames" in r.stderr, "empty run: %r" % r.stderr)
    r = analyze("render", "--help")
    check(r.stdout.startswith("usage: tumbler-analyze render"), "render --help: %r" % r.stdout)
    analyze("render", path, "--at", 1, "-o", out, status=1)                        # no --view
    analyze("render", path, "--at", 1, "--view", "side", "-o", out, status=1)
    analyze("render", path, "--at", 1, "--view", "slices:1,,2", "-o", out, status=1)
    analyze("render", path, "--at", 1, "--view", "top", "--colours", "sepia", "-o", out, status=1)
    analyze("render", path, "--view", "top", "-o", out, status=1)                  # no --at
    analyze("render", path, "--at", 1, "--view", "top", "-o", "/nonexistent/dir/x", status=3)
    print("test_analyze_render: all checks passed")


main()
