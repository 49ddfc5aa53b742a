"""tumbler-analyze report on a real, tiny run (a 12-long demo drum at omega = 2,
three revolutions, a profile and a frame every revolution: under a second).

- the page DIR/index.html is written (exit 0); it has no script and no
  network address; every product has its section; every <img> is a relative
  path to a PNG inside DIR that decodes;
- the products that can run here (spacetime, profiles, radial, surface for
  each species) are ok, and the command each section shows, run again in a
  scratch folder, makes a CSV identical byte for byte to the report's;
- the run's identity: N per species as h5py counts them, revolutions
  reached 3, the scene's path; the angle of repose in the numbers table is
  the one `radial --at 3 --average 10` prints;
- failures are sections, not the end of the report: a run without frames
  has radial and the renders "not run" with the reason, and with the run's
  segment file removed every product fails with its own message ("missing")
  while the page is still written and the summary on stdout lists them;
- merge runs (`--event 1`) only after bands reported an event: on a
  synthetic run whose two m bands merge over a vanishing s band, the
  numbers say 1 merge event and merge is ok (or, in a binary without
  bands, merge is "not run" saying so);
- no product (a child process) reports a sanitizer error in its log;
- a RUNDIR that is not a folder exits 2, a report folder that cannot be
  made exits 3.
"""
import html.parser
import os
import re
import shlex
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import analyze_common as ac  # noqa: E402
from analyze_common import ANALYZE, TUMBLER, WORK, analyze, check, png_size  # noqa: E402

import h5py  # noqa: E402
import numpy as np  # noqa: E402

SRC = os.environ.get("SRC") or ac.fail("SRC not set")


class Page(html.parser.HTMLParser):
    """Sections (id -> text inside), images (section, src), scripts, and the
    text of each <pre class="cmd">."""

    def __init__(self):
        super().__init__()
        self.section, self.sections, self.images, self.scripts = None, {}, [], 0
        self.cmds, self.in_cmd, self.urls = {}, False, []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "section":
            self.section = a.get("id")
            self.sections[self.section] = ""
        elif tag == "img":
            self.images.append((self.section, a.get("src", "")))
        elif tag == "script":
            self.scripts += 1
        elif tag == "pre" and a.get("class") == "cmd":
            self.in_cmd = True
            self.cmds[self.section] = ""
        for k in ("src", "href"):
            if k in a:
                self.urls.append(a[k])

    def handle_endtag(self, tag):
        if tag == "pre":
            self.in_cmd = False

    def handle_data(self, data):
        if self.section is not None:
            self.sections[self.section] += data
        if self.in_cmd:
            self.cmds[self.section] += data


def make_run(name, frame_every):
    text = open(os.path.join(SRC, "runs", "demo.scene")).read().split("\n[output]")[0]  # own [output] below
    text = re.sub(r"(?m)^length = 24$", "length = 12", text)
    text = re.sub(r"(?m)^omega = 0.2$", "omega = 2", text)
    check("length = 12" in text and "omega = 2\n" in text, "demo.scene changed its drum lines")
    scene = os.path.join(WORK, name + ".scene")
    open(scene, "w").write(text + "\n[output]\nprofile_every = 1\nframe_every = %d\n" % frame_every)
    rd = os.path.join(WORK, name)
    for args in (["init", scene, rd], ["advance", rd, "--to-rev", "3", "--threads", "1"]):
        r = subprocess.run([TUMBLER] + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        check(r.returncode == 0, "tumbler %s: %s" % (" ".join(args), r.stderr))
    return rd


def check_logs(d):
    """The products ran as children: their stderr is in DIR/logs."""
    logs = os.path.join(d, "logs")
    for name in sorted(os.listdir(logs)):
        text = open(os.path.join(logs, name), errors="replace").read()
        check("Sanitizer" not in text and "runtime error" not in text, "sanitizer report in %s:\n%s" % (name, text))


def read_page(d):
    p = Page()
    p.feed(open(os.path.join(d, "index.html")).read())
    return p


def status_of(page, sid):
    """The status paragraph follows the title: the earliest status word."""
    text = page.sections.get(sid)
    check(text is not None, "no section %s in the page (sections: %s)" % (sid, sorted(page.sections)))
    found = [(m.start(), w) for w in ("not run", "FAILED", "skipped", "ok")
             for m in [re.search(r"\b%s\b" % w, text)] if m]
    check(found, "section %s has no status: %r" % (sid, text[:300]))
    return min(found)[1]


def check_images(page, d):
    for sid, src in page.images:
        check(src and not src.startswith("/") and ":" not in src and ".." not in src,
              "image of %s is not a relative path inside the report: %r" % (sid, src))
        path = os.path.join(d, src)
        check(os.path.isfile(path), "image %s of section %s is missing" % (src, sid))
        w, h = png_size(path)
        check(w > 100 and h > 100, "image %s is %dx%d" % (src, w, h))


def write_merging_run(rd):
    """A synthetic run folder whose profiles (60 slices, 135 d^3 of solid
    each, as the D = 30 validation drum) have two m bands drifting together
    over an s band that vanishes at revolution 15, 30 revolutions in all, and
    two frames (revolutions 10 and 30): bands finds one merge event there."""
    sp = {"b": 0, "m": 1, "s": 2}

    def layout(t):
        k = max(0, t - 10)
        if k < 5:
            return [(0, 6, "s"), (6, 16, "b"), (16, 22 + k, "m"), (22 + k, 32 - k, "s"), (32 - k, 38, "m"),
                    (38, 48, "b"), (48, 60, "s")]
        return [(0, 6, "s"), (6, 16, "b"), (16, 38, "m"), (38, 48, "b"), (48, 60, "s")]

    T = 30
    vol = np.zeros((T, 3, 60))
    for t in range(T):
        for lo, hi, c in layout(t):
            vol[t, :, lo:hi] = 0.5 * 30
            vol[t, sp[c], lo:hi] = 3.0 * 30
    # one particle per slice and species on a line, the same z before and after
    z = np.repeat(np.arange(60) + 0.5, 3)
    species = np.tile(np.arange(3, dtype=np.int32), 60)
    frame = np.stack([np.zeros_like(z), np.full_like(z, -3.0), z], axis=1)
    os.makedirs(os.path.join(rd, "output"))
    open(os.path.join(rd, "scene.ini"), "w").write("; synthetic\n[run]\nrevolutions = 30\n")
    with h5py.File(os.path.join(rd, "output", "run.h5"), "w") as f:
        f.attrs["dt"] = 0.01
        f.attrs["omega"] = 2 * np.pi
        f.create_dataset("particles/all/box/edges", data=np.array([10.0, 10.0, 60.0]))
        names = np.array([b"b", b"m", b"s"], dtype="S1")
        g = f.create_group("observables/axial_volume")
        g.attrs["slice_width"] = 1.0
        g.attrs["species_names"] = names
        g["value"] = vol
        g["step"] = np.arange(1, T + 1, dtype=np.int64) * 100
        g["time"] = np.arange(1, T + 1, dtype=np.float64)
        a = f["particles/all"]
        a["species"] = species
        a["species"].attrs["species_names"] = names
        a["diameter"] = np.ones(len(z))
        a["position/value"] = np.array([frame, frame], dtype=np.float32)
        a["position/step"] = np.array([1000, 3000], dtype=np.int64)
        a["position/time"] = np.array([10.0, 30.0])


def test_merge_section():
    """merge runs only when bands reported an event; its output is in the
    numbers. Without bands in the binary, merge is "not run" for that."""
    rd = os.path.join(WORK, "merging")
    write_merging_run(rd)
    d = os.path.join(WORK, "rep-merge")
    analyze("report", rd, "-o", d)
    check_logs(d)
    page = read_page(d)
    has_bands = subprocess.run([ANALYZE, "bands", "--help"], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL).returncode == 0
    if not has_bands:
        check(status_of(page, "merge") == "not run" and "bands did not succeed" in page.sections["merge"],
              "merge without bands: %r" % page.sections["merge"][:300])
        return
    check(status_of(page, "bands") == "ok", "bands on the merging run: %r" % page.sections["bands"][:400])
    num = page.sections["numbers"]
    check(re.search(r"merge events\s*1\b", num), "merge events in the numbers: %r" % num)
    check(re.search(r"segregation along the axis\s*segregation at rev 30: the largest species contrast", num)
          and "not yet segregated" not in num, "the banded run is said to be segregated: %r" % num)
    check(status_of(page, "merge") == "ok", "merge after an event: %r" % page.sections["merge"][:400])
    check("--event 1" in page.cmds.get("merge", ""), "merge's command: %r" % page.cmds.get("merge"))
    check_images(page, d)


def test_mixed_section():
    """A mixed bed (fractions 1/3 each with Gaussian noise of 0.5/sqrt(V),
    half the documented sampling noise): the numbers say it is not yet
    segregated, in place of bands, and no merge event."""
    rd = os.path.join(WORK, "mixed")
    os.makedirs(os.path.join(rd, "output"))
    open(os.path.join(rd, "scene.ini"), "w").write("; synthetic mixed bed\n[run]\nrevolutions = 40\n")
    rng = np.random.default_rng(3)
    V, T = 135.0, 40
    phi = np.clip(1 / 3 + rng.normal(0, 0.5 / np.sqrt(V), (T, 3, 60)), 0.01, None)
    with h5py.File(os.path.join(rd, "output", "run.h5"), "w") as f:
        f.attrs["dt"] = 0.01
        f.attrs["omega"] = 2 * np.pi
        f.create_dataset("particles/all/box/edges", data=np.array([10.0, 10.0, 60.0]))
        g = f.create_group("observables/axial_volume")
        g.attrs["slice_width"] = 1.0
        g.attrs["species_names"] = np.array([b"b", b"m", b"s"], dtype="S1")
        g["value"] = phi / phi.sum(1, keepdims=True) * V
        g["step"] = np.arange(1, T + 1, dtype=np.int64) * 100
        g["time"] = np.arange(1, T + 1, dtype=np.float64)
    d = os.path.join(WORK, "rep-mixed")
    analyze("report", rd, "-o", d)
    num = read_page(d).sections["numbers"]
    check(re.search(r"segregation along the axis\s*not yet segregated at rev 40", num)
          and "majority colours are fluctuations" in num and re.search(r"merge events\s*0\b", num),
          "the mixed bed's numbers: %r" % num)


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    rd = make_run("run", 1)
    d = os.path.join(WORK, "rep")
    r = analyze("report", rd, "-o", d)
    check("wrote %s/index.html" % d in r.stdout, "report's wrote line: %r" % r.stdout)
    check(re.search(r"report: \d+ products: \d+ ok", r.stdout), "report's summary: %r" % r.stdout)
    check_logs(d)
    page = read_page(d)
    check(page.scripts == 0, "the page has %d scripts" % page.scripts)
    check(not any(u.startswith(("http:", "https:", "//")) for u in page.urls), "network address in %s" % page.urls)

    with h5py.File(os.path.join(rd, "output", "run.h5"), "r") as f:
        sp = f["particles/all/species"][...]
        names = [s.decode() for s in f["particles/all/species"].attrs["species_names"]]
    products = ["spacetime", "profiles", "radial"] + ["surface-" + n for n in names] + \
        ["render-top", "render-bottom"] + ["render-species-" + n for n in names] + ["render-slices", "bands", "merge"]
    for sid in products:
        st = status_of(page, sid)
        if st == "FAILED":
            check("Its message:" in page.sections[sid], "failed %s shows no message" % sid)
    check_images(page, d)

    # what runs here is ok, and its shown command makes the same CSV again
    regen = os.path.join(WORK, "regen")
    os.makedirs(regen)
    for sid in ["spacetime", "profiles", "radial"] + ["surface-" + n for n in names]:
        check(status_of(page, sid) == "ok", "%s: %s" % (sid, page.sections[sid][:400]))
        check(any(s == sid and src == sid + ".png" for s, src in page.images), "%s has no figure %s.png" % (sid, sid))
        cmd = page.cmds.get(sid, "")
        m = re.match(r"cd (.+?) && (.+)$", cmd.strip())
        check(m is not None, "%s's command: %r" % (sid, cmd))
        argv = shlex.split(m.group(2))
        check(os.path.realpath(argv[0]) == os.path.realpath(ANALYZE), "%s runs %s" % (sid, argv[0]))
        x = subprocess.run(argv, cwd=regen, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        check(x.returncode == 0, "%s's command again: %s" % (sid, x.stderr))
        check(open(os.path.join(regen, sid + ".csv"), "rb").read() == open(os.path.join(d, sid + ".csv"), "rb").read(),
              "%s: the command in the page makes a different CSV" % sid)

    run_text = page.sections["run"]
    want = "N = %d: " % len(sp) + ", ".join("%s %d" % (n, np.count_nonzero(sp == c)) for c, n in enumerate(names))
    check(want in run_text, "identity: %r not in %r" % (want, run_text))
    check(re.search(r"revolutions reached\s*3 \(step \d+\)", run_text), "revolutions reached: %r" % run_text)
    check(os.path.join(rd, "scene.ini") in run_text, "scene path not in %r" % run_text)
    x = analyze("radial", rd, "--at", 3, "--average", 10, "-o", os.path.join(WORK, "ra"))
    ang = float(re.search(r"angle of repose (-?[0-9.]+) deg", x.stdout).group(1))
    num = page.sections["numbers"]
    m = re.search(r"dynamic angle of repose\s*(-?[0-9.]+)", num)
    check(m is not None and abs(float(m.group(1)) - ang) < 0.006, "angle in the page %r, radial says %.3f" % (num, ang))

    # a run without frames: radial and render not run, the rest still there
    rd2 = make_run("noframes", 1000)
    d2 = os.path.join(WORK, "rep2")
    r = analyze("report", rd2, "-o", d2)
    check_logs(d2)
    page = read_page(d2)
    for sid in ["radial", "render-top", "render-slices"]:
        check(status_of(page, sid) == "not run" and "no frames" in page.sections[sid],
              "%s without frames: %r" % (sid, page.sections[sid][:300]))
    check(status_of(page, "spacetime") == "ok", "spacetime without frames")
    check("radial" in r.stdout.split("failed")[-1], "summary does not list radial: %r" % r.stdout)
    check_images(page, d2)

    # every sample gone: every product fails with its own message
    for seg in os.listdir(os.path.join(rd2, "output")):
        if seg.startswith("seg-"):
            os.remove(os.path.join(rd2, "output", seg))
    d3 = os.path.join(WORK, "rep3")
    r = analyze("report", rd2, "-o", d3)
    check_logs(d3)
    page = read_page(d3)
    for sid in ["spacetime", "profiles"] + ["surface-" + n for n in names]:
        check(status_of(page, sid) in ("FAILED", "not run") and "missing" in page.sections[sid],
              "%s with its samples gone: %r" % (sid, page.sections[sid][:400]))
    check(re.search(r"failed \(.*spacetime", r.stdout), "summary: %r" % r.stdout)

    test_merge_section()
    test_mixed_section()

    # the page cannot be written; not a run folder
    analyze("report", rd, "-o", os.path.join(rd, "scene.ini", "rep"), status=3)
    analyze("report", os.path.join(rd, "scene.ini"), status=2)
    analyze("report", status=1)
    print("test_analyze_report: %d checks passed" % ac.checks)


if __name__ == "__main__":
    main()
