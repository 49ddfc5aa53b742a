"""The report's figures: z rulers on the drum renders, a caption of its own
for every image.

- `render --view top` of a synthetic frame (D = 10, L = 20: 60 pixels per d)
  has, in the strip under the drum, a light grey (200, 200, 200) major tick
  of 8 pixels at every z = k d (1 d apart: the first of 1, 2, 5, 10, ...
  at least 60 pixels apart), at pixel column 10 + 60 k as the documented
  scale puts it, half-length minor ticks between, nothing else in the tick
  rows, and label pixels under every major tick; on a 240-long drum (6
  pixels per d) the major ticks are 10 d apart;
- a report on a real tiny run, and one on a synthetic run with a merge event
  (merge writes six images into one section), has no two <figcaption>s
  alike, and as many captions as images.
"""
import os
import re
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import analyze_common as ac  # noqa: E402
from analyze_common import WORK, analyze, check, read_png, write_frames  # noqa: E402
import test_analyze_report_health as hr  # noqa: E402
import test_analyze_report as tr  # noqa: E402

GREY = (200, 200, 200)
BG = (24, 24, 28)


def check_ruler(L, D, scale, step, name):
    path = os.path.join(WORK, name + ".h5")
    write_frames(path, [[(0.0, -D / 4, L / 2)]], [0], [1.0], D / 2, L)
    out = os.path.join(WORK, name)
    analyze("render", path, "--at", 1, "--view", "top", "-o", out)
    w, h, px = read_png(out + ".png")
    base = 10 + int(round(D * scale)) + 2          # the base line under the drum
    check(h == 10 + int(round(D * scale)) + 10 + 48, "%s: height %d" % (name, h))
    majors = [10 + int(k * step * scale) for k in range(int(L / step) + 1)]
    for x in majors:
        check(all(px[y][x] == GREY for y in range(base, base + 8)), "%s: no 8-pixel tick at column %d: %s"
              % (name, x, [px[y][x] for y in range(base, base + 8)]))
        label = [px[y][xx] for y in range(base + 10, base + 24) for xx in range(max(0, x - 14), min(w, x + 15))]
        check(GREY in label, "%s: no label under the tick at column %d" % (name, x))
    # the tick rows below the minor ticks' length hold the major ticks only
    row = base + 6
    got = [x for x in range(w) if px[row][x] == GREY]
    check(got == majors, "%s: long ticks at %s, want %s" % (name, got[:20], majors[:20]))
    half = 10 + int(0.5 * step * scale)
    check(px[base + 2][half] == GREY and px[base + 6][half] == BG, "%s: no minor tick at column %d" % (name, half))


def captions(page_path):
    text = open(page_path).read()
    caps = re.findall(r"<figcaption>(.*?)</figcaption>", text, re.S)
    imgs = re.findall(r"<img ", text)
    check(len(caps) == len(imgs) and caps, "%s: %d captions for %d images" % (page_path, len(caps), len(imgs)))
    # the caption without the file name that each one ends with
    bare = [re.sub(r"\s*<code>.*?</code>\s*$", "", c) for c in caps]
    seen = {}
    for c, full in zip(bare, caps):
        check(c not in seen, "%s: two images with the caption %r:\n%s\n%s" % (page_path, c, seen.get(c), full))
        seen[c] = full
    return len(caps)


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    check_ruler(20.0, 10.0, 60, 1, "ruler20")
    check_ruler(240.0, 30.0, 6, 10, "ruler240")

    rd = hr.make_run("run")
    d = os.path.join(WORK, "rep")
    analyze("report", rd, "-o", d)
    n = captions(os.path.join(d, "index.html"))
    check(n >= 12, "the tiny run's report has %d images" % n)

    rm = os.path.join(WORK, "merging")
    tr.write_merging_run(rm)
    d = os.path.join(WORK, "rep-merge")
    analyze("report", rm, "-o", d)
    text = open(os.path.join(d, "index.html")).read()
    merge_imgs = len(re.findall(r'<img src="merge-', text))
    check(merge_imgs in (0, 6), "merge images: %d" % merge_imgs)
    captions(os.path.join(d, "index.html"))
    print("test_analyze_report_figures: %d checks passed" % ac.checks)


if __name__ == "__main__":
    main()
