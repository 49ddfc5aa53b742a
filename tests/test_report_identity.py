"""tumbler-analyze report takes the run's identity from the engine's record,
`tumbler info --json RUNDIR` (docs/json.md), not from a reader of its own:
- on a real run the page's rows say what the human `tumbler info` says (the
  checkpoint, its step and revolutions, the state hash, N per species) and
  what the scene says (L, D, omega, [run] revolutions), and the command it
  names gives that record again;
- a target raised in scene.ini during the run shows at the next report;
- without an engine (TUMBLER not executable), with an engine that prints no
  JSON, an unknown format_version, or an engine that refuses the run, the
  page still comes out (exit 0), says why in the checkpoint row, and takes
  N per species from output/run.h5 (counted here with h5py);
- a folder with only output/run.h5 (no scene.ini: an H5MD file from another
  code) gets a report, the identity from run.h5."""
import html.parser
import json
import os
import re
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import analyze_common as ac  # noqa: E402
from analyze_common import ANALYZE, TUMBLER, WORK, check  # noqa: E402

import h5py  # noqa: E402
import numpy as np  # noqa: E402

SRC = os.environ.get("SRC") or ac.fail("SRC not set")
shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)


class Rows(html.parser.HTMLParser):
    """The <th>/<td> rows of <section id="run">, as text."""

    def __init__(self):
        super().__init__()
        self.in_run, self.cell, self.key, self.rows = False, None, None, {}

    def handle_starttag(self, tag, attrs):
        if tag == "section":
            self.in_run = dict(attrs).get("id") == "run"
        elif self.in_run and tag in ("th", "td"):
            self.cell = tag
            if tag == "th":
                self.key = ""
            else:
                self.rows[self.key] = ""

    def handle_endtag(self, tag):
        if tag in ("th", "td"):
            self.cell = None
        elif tag == "section":
            self.in_run = False

    def handle_data(self, data):
        if self.cell == "th":
            self.key += data
        elif self.cell == "td":
            self.rows[self.key] += data


def report(rd, env=None, name="rep"):
    out = os.path.join(WORK, name)
    e = dict(os.environ)
    e.update(env or {})
    r = subprocess.run([ANALYZE, "report", rd, "-o", out], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       text=True, env=e)
    check(r.returncode == 0, "report %s exited %d: %s" % (rd, r.returncode, r.stderr))
    check("AddressSanitizer" not in r.stderr and "runtime error" not in r.stderr, "sanitizer: %s" % r.stderr)
    p = Rows()
    p.feed(open(os.path.join(out, "index.html")).read())
    return p.rows


def tumbler(*args):
    r = subprocess.run([TUMBLER] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    check(r.returncode == 0, "tumbler %s: %s" % (" ".join(args), r.stderr))
    return r.stdout


def h5_counts(rd):
    with h5py.File(os.path.join(rd, "output", "run.h5"), "r") as f:
        sp = f["particles/all/species"][()]
        names = [n.decode() for n in f["particles/all/species"].attrs["species_names"]]
    return "N = %d: " % len(sp) + ", ".join("%s %d" % (n, np.count_nonzero(sp == c)) for c, n in enumerate(names))


# a small run: the demo turned faster, 3 revolutions, 2 done, profiles only
text = open(os.path.join(SRC, "runs", "demo.scene")).read().split("\n[output]")[0]
text = re.sub(r"(?m)^omega = .*$", "omega = 2.0", text)
text = re.sub(r"(?m)^revolutions = .*$", "revolutions = 3", text) + "\n[output]\nprofile_every = 1\nframe_every = 0\n"
scene = os.path.join(WORK, "small.scene")
open(scene, "w").write(text)
rd = os.path.join(WORK, "run")
tumbler("init", scene, rd)
tumbler("advance", rd, "--to-rev", "2", "--threads", "1")
info = dict(l.split(": ", 1) for l in tumbler("info", rd).splitlines() if ": " in l)

rows = report(rd)
ck = rows.get("checkpoint", "")
check(ck.startswith(info["checkpoint"] + ": step %s, revolution 2 (2 completed), state hash %s"
                    % (info["step"], info["state-hash"])), "checkpoint row %r, info %r" % (ck, info))
n, per = info["N"].split("  ", 1)
want = "N = %s: " % n + ", ".join(per.replace("  ", ", ").split(", "))
check(rows.get("particles", "").strip() == want, "particles row %r, info says %r" % (rows.get("particles"), want))
check(want == h5_counts(rd), "the engine's N per species %r, run.h5's %r" % (want, h5_counts(rd)))
check(rows.get("drum", "").strip() == "length L = 24 d, diameter D = 16 d, \u03c9 = 2", "drum row %r" % rows.get("drum"))
check(re.search(r"^2 \(step %s\) of the scene's 3$" % info["step"], rows.get("revolutions reached", "").strip()),
      "revolutions row %r" % rows.get("revolutions reached"))
# the command the page names gives the record again
m = re.search(r"state hash [0-9a-f]{32}\s*(.+ info --json \S+) \(tumbler ", ck)
check(m is not None, "no engine command in %r" % ck)
if m:
    argv = m.group(1).split()
    check(os.path.realpath(argv[0]) == os.path.realpath(TUMBLER), "the page's engine %r" % argv[0])
    again = json.loads(subprocess.run(argv, stdout=subprocess.PIPE, text=True).stdout)
    check(again["state_hash"] == info["state-hash"], "the page's command gives %r" % again["state_hash"])

# --- the target raised mid-run: the next report has it
ini = os.path.join(rd, "scene.ini")
raised = re.sub(r"(?m)^revolutions = 3$", "revolutions = 5", open(ini).read())
open(ini, "w").write(raised)
rows = report(rd, name="rep5")
check(rows.get("revolutions reached", "").strip().endswith("of the scene's 5"),
      "after raising the target: %r" % rows.get("revolutions reached"))

# --- no usable engine: the page says why, the identity is run.h5's
fake = os.path.join(WORK, "fake-engine")
cases = [
    ("missing", {"TUMBLER": os.path.join(WORK, "no-such-engine")}, "is not an executable"),
    ("prose", "#!/bin/sh\necho 'step: 3005'\n", "not JSON"),
    ("v2", "#!/bin/sh\necho '{\"format\": \"tumbler-info\", \"format_version\": 2}'\n", "format_version"),
    ("refuses", "#!/bin/sh\necho 'tumbler: scene.ini: line 3: no such key' >&2\nexit 2\n",
     "exited 2: tumbler: scene.ini: line 3: no such key"),
]
for name, how, says in cases:
    env = how
    if isinstance(how, str):
        path = fake + "-" + name
        open(path, "w").write(how)
        os.chmod(path, 0o755)
        env = {"TUMBLER": path}
    rows = report(rd, env, name="rep-" + name)
    ck = rows.get("checkpoint", "")
    check(ck.startswith("no record from the engine: ") and says in ck, "%s: checkpoint row %r" % (name, ck))
    check(rows.get("particles", "").strip() == h5_counts(rd), "%s: particles %r" % (name, rows.get("particles")))
    check("of the scene's" not in rows.get("revolutions reached", ""),
          "%s: a target without the engine: %r" % (name, rows.get("revolutions reached")))

# --- only output/run.h5, no scene: another code's H5MD
other = os.path.join(WORK, "other")
shutil.copytree(os.path.join(rd, "output"), os.path.join(other, "output"))
rows = report(other, name="rep-other")
check("not a tumbler run (no scene.ini)" in rows.get("checkpoint", ""), "other code: %r" % rows.get("checkpoint"))
check(rows.get("particles", "").strip() == h5_counts(rd), "other code: particles %r" % rows.get("particles"))

print("test_report_identity: %d checks passed" % ac.checks)
print("%d passed, 0 failed" % ac.checks)
