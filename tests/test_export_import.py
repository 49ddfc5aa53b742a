"""`tumbler export --at` and `tumbler import-lammps` (docs/output.md,
"Exporting a frame"; docs/scene.md, "Particles from LAMMPS"), read back by
parsers written here and against h5py's reading of run.h5:

- export --at REV / --step S / --at last of any recorded frame to the fill
  CSV, extended XYZ and LAMMPS data: counts, species, types, diameters,
  positions and velocities equal the frame's float32 values exactly, the
  time and dt equal run.h5's; the frame is found in the segments when
  run.h5 is missing or stale; a revolution with no frame is refused naming
  run.h5 and the range there is.
- round trips: the exported CSV as a scene's [fill] particles gives a run
  whose step-0 particles are the frame's, bit for bit; the LAMMPS data file
  imported gives back the CSV byte for byte; a dump written here likewise.
- the overlap report (counts and ids; keep, drop, refuse), type mapping,
  and bad input (lying counts, unknown types, truncated and garbled files,
  fuzz-like): exit 2 with a message naming the file, never a crash.

Environment (set by ctest): TUMBLER, SRC, WORK, HDF5_PLUGIN_PATH.
"""
import math
import os
import random
import re
import shutil
import subprocess
import sys


def fail(msg):
    print("test_export_import: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


try:
    import numpy as np
    import h5py
except ImportError as e:
    fail("%s (Debian: apt install python3-numpy python3-h5py)" % e)

TUMBLER, SRC, WORK = (os.environ[k] for k in ("TUMBLER", "SRC", "WORK"))
shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)
checks = 0


def check(cond, msg):
    global checks
    checks += 1
    if not cond:
        fail(msg)


def run(*args, status=0):
    r = subprocess.run([TUMBLER] + [str(a) for a in args], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True)
    if status is not None and r.returncode != status:
        fail("tumbler %s exited %d, expected %d\nstdout:\n%s\nstderr:\n%s"
             % (" ".join(map(str, args)), r.returncode, status, r.stdout, r.stderr))
    return r


def w(name, text):
    p = os.path.join(WORK, name)
    with open(p, "w") as f:
        f.write(text)
    return p


def read(p):
    with open(p) as f:
        return f.read()


# ------------------------------------------------------------- a run with frames

base = read(os.path.join(SRC, "tests", "fixtures", "tiny.scene"))
check("frame_every_steps = 100" in base and "\nomega = 2\n" in base, "tiny.scene changed")
# omega 0.5: settled at the end of revolution 1 (calm: no particle pressed
# into the wall beyond what init accepts, so the frame can start a run)
scene_text = base.replace("frame_every_steps = 100",
                          "frame_every_steps = 100\nframe_every = 1\nframe_velocities = yes")
scene_text = scene_text.replace("\nomega = 2\n", "\nomega = 0.5\n")
scene = w("drum.scene", scene_text)
rundir = os.path.join(WORK, "run")
run("init", scene, rundir)
run("advance", rundir, "--to-rev", "1")
first_index = os.path.join(WORK, "run-first.h5")
shutil.copy(os.path.join(rundir, "output", "run.h5"), first_index)   # a stale index, below
run("advance", rundir, "--steps", "250")

with h5py.File(os.path.join(rundir, "output", "run.h5"), "r") as f:
    dt = float(f.attrs["dt"])
    steps = f["particles/all/position/step"][...]
    times = f["particles/all/position/time"][...]
    pos = f["particles/all/position/value"][...]
    vsteps = f["particles/all/velocity/step"][...]
    vel = f["particles/all/velocity/value"][...]
    species = f["particles/all/species"][...]
    diameter = f["particles/all/diameter"][...]
    ids = f["particles/all/id"][...]
names = ["b", "m", "s"]
n = len(species)
omega = 0.5
rev1 = int(math.ceil(1 * (2 * math.pi / omega) / dt))
check(rev1 in list(steps), "no frame at the end of revolution 1 (step %d): %s" % (rev1, steps))
k1 = list(steps).index(rev1)
check(list(vsteps) == list(steps), "velocities not at every frame step")


def frame(k):
    return {"step": int(steps[k]), "time": float(times[k]), "pos": pos[k].astype(np.float64),
            "vel": vel[k].astype(np.float64)}


def parse_csv(p):
    lines = read(p).splitlines()
    check(lines[0] == "species,d,x,y,z,vx,vy,vz,wx,wy,wz", "%s: header %r" % (p, lines[0]))
    rows = [l.split(",") for l in lines[1:]]
    check(all(len(r) == 11 for r in rows), "%s: rows of 11 fields" % p)
    return [r[0] for r in rows], np.array([[float(x) for x in r[1:]] for r in rows])


def check_csv(p, fr, what):
    sp, v = parse_csv(p)
    check(len(sp) == n, "%s: %d rows, %d particles" % (what, len(sp), n))
    check(sp == [names[c] for c in species], "%s: species differ" % what)
    check(np.array_equal(v[:, 0], diameter), "%s: diameters differ" % what)
    check(np.array_equal(v[:, 1:4], fr["pos"]), "%s: positions differ from run.h5's" % what)
    check(np.array_equal(v[:, 4:7], fr["vel"]), "%s: velocities differ from run.h5's" % what)
    check(np.all(v[:, 7:10] == 0), "%s: frames hold no angular velocities: zero" % what)


def parse_xyz(p):
    lines = read(p).splitlines()
    count = int(lines[0])
    head = dict(re.findall(r'(\w+)=("[^"]*"|\S+)', lines[1]))
    props = head["Properties"].split(":")
    cols, k = {}, 0
    for i in range(0, len(props), 3):
        cols[props[i]] = (k, props[i + 1], int(props[i + 2]))
        k += int(props[i + 2])
    rows = [l.split() for l in lines[2:]]
    check(len(rows) == count and all(len(r) == k for r in rows), "%s: %d rows of %d" % (p, count, k))
    return head, cols, rows


def parse_lammps_data(p):
    """A separate reader of read_data's format (atom_style sphere)."""
    lines = read(p).splitlines()
    header, comments, sections, cur = {}, [], {}, None
    for line in lines[1:]:
        if line.startswith("#"):
            comments.append(line)
        body = line.split("#")[0].strip()
        if not body:
            continue
        t = body.split()
        if cur is None and re.match(r"^[-+0-9.]", t[0]):
            if t[-1] == "atoms":
                header["atoms"] = int(t[0])
            elif t[-2:] == ["atom", "types"]:
                header["types"] = int(t[0])
            elif t[-1] in ("xhi", "yhi", "zhi"):
                header[t[-2]] = (float(t[0]), float(t[1]))
            continue
        if not re.match(r"^[-+0-9.]", t[0]):
            cur = line.strip()
            sections[cur] = []
            continue
        sections[cur].append(t)
    return header, comments, sections, lines


# ------------------------------------------------------------------ export --at

for at, k, label in (("1", k1, "--at 1"),):
    out = {e: os.path.join(WORK, "f1." + e) for e in ("csv", "xyz", "data")}
    r = run("export", rundir, "--at", at, "--csv", out["csv"], "--xyz", out["xyz"], "--lammps", out["data"])
    fr = frame(k)
    check("step %d" % fr["step"] in r.stdout, "export does not say the step: %s" % r.stdout)
    check_csv(out["csv"], fr, label + " csv")

    head, cols, rows = parse_xyz(out["xyz"])
    check(head["Lattice"] == '"8 0 0 0 8 0 0 0 6"', "xyz Lattice: %s" % head["Lattice"])
    check(head["Origin"] == '"-4 -4 0"', "xyz Origin: %s" % head.get("Origin"))
    check(float(head["Time"]) == fr["time"], "xyz Time %s, run.h5 %r" % (head["Time"], fr["time"]))
    check(int(head["step"]) == fr["step"] and float(head["dt"]) == dt, "xyz step/dt")
    check(set(cols) >= {"species", "id", "pos", "radius", "diameter", "velo"}, "xyz columns %s" % cols)
    check(cols["pos"][1:] == ("R", 3) and cols["species"][1:] == ("S", 1), "xyz column types")
    c = cols["pos"][0]
    xyz = np.array([[float(x) for x in r_[c:c + 3]] for r_ in rows])
    check(np.array_equal(xyz, fr["pos"]), "xyz positions differ from run.h5's")
    rad = np.array([float(r_[cols["radius"][0]]) for r_ in rows])
    check(np.array_equal(2 * rad, diameter), "xyz radii are not half the diameters")
    c = cols["velo"][0]
    check(np.array_equal(np.array([[float(x) for x in r_[c:c + 3]] for r_ in rows]), fr["vel"]),
          "xyz velocities differ")
    check([r_[0] for r_ in rows] == [names[s] for s in species], "xyz species differ")
    check([int(r_[cols["id"][0]]) for r_ in rows] == list(ids), "xyz ids differ")

    header, comments, sec, _ = parse_lammps_data(out["data"])
    check(header["atoms"] == n and header["types"] == 3, "data header %s" % header)
    lo, hi = header["xlo"]
    check(lo <= -4 and hi >= 4 and header["zlo"][0] <= 0 and header["zlo"][1] >= 6,
          "data box does not hold the drum: %s" % header)
    dtc = [l for l in comments if re.match(r"# dt = ", l)]
    check(len(dtc) == 1 and float(dtc[0].split()[3]) == dt, "data dt comment: %s" % dtc)
    check(any("1 = b, 2 = m, 3 = s" in l for l in comments), "data types comment: %s" % comments)
    atoms = sec.get("Atoms # sphere")
    check(atoms is not None and len(atoms) == n, "data Atoms # sphere: %s" % list(sec))
    a = np.array([[float(x) for x in t] for t in atoms])
    check(list(a[:, 0].astype(int)) == list(ids + 1), "data ids are not id + 1")
    check(list(a[:, 1].astype(int)) == list(species + 1), "data types are not species + 1")
    check(np.array_equal(a[:, 2], diameter), "data diameters differ")
    check(np.allclose(math.pi / 6 * a[:, 2] ** 3 * a[:, 3], a[:, 2] ** 3, rtol=1e-15),
          "data density does not give m = d^3")
    check(np.array_equal(a[:, 4:7], fr["pos"]), "data positions differ from run.h5's")
    v = np.array([[float(x) for x in t] for t in sec["Velocities"]])
    check(np.array_equal(v[:, 1:4], fr["vel"]) and np.all(v[:, 4:7] == 0), "data velocities differ")
    snippet = read(os.path.join(WORK, "f1.in"))
    check("read_data       f1.data" in snippet and ("variable        dt equal %r" % dt) in snippet,
          "input snippet: %s" % snippet)
    check("group           s type 3" in snippet, "input snippet types")

# --step, --at last, and the frame in the second segment
last = len(steps) - 1
run("export", rundir, "--step", int(steps[last - 1]), "--csv", os.path.join(WORK, "s.csv"))
check_csv(os.path.join(WORK, "s.csv"), frame(last - 1), "--step")
run("export", rundir, "--at", "last", "--csv", os.path.join(WORK, "last.csv"))
check_csv(os.path.join(WORK, "last.csv"), frame(last), "--at last")

# no frame at revolution 3: refused, naming run.h5 and the range
r = run("export", rundir, "--at", "3", "--csv", os.path.join(WORK, "x.csv"), status=2)
check("output/run.h5" in r.stderr and "steps %d..%d" % (steps[0], steps[-1]) in r.stderr,
      "no-frame message: %s" % r.stderr)
check(not os.path.exists(os.path.join(WORK, "x.csv")), "a refused export wrote its file")
r = run("export", rundir, "--at", "3", "--nearest", "--csv", os.path.join(WORK, "x.csv"))
check_csv(os.path.join(WORK, "x.csv"), frame(last), "--nearest")
r = run("export", rundir, "--step", int(steps[0]) + 1, "--csv", os.path.join(WORK, "x.csv"), status=2)
check("no frame at step" in r.stderr, "--step without a frame: %s" % r.stderr)
run("export", rundir, "--at", "x", "--csv", os.path.join(WORK, "x.csv"), status=1)
run("export", rundir, "--at", "1", status=1)   # nothing to write
run("export", rundir, "--at", "1", "--step", "5", "--csv", os.path.join(WORK, "x.csv"), status=1)

# every frame into one extended XYZ and one LAMMPS dump (OVITO's trajectories)
allx, alld = os.path.join(WORK, "all.xyz"), os.path.join(WORK, "all.dump")
r = run("export", rundir, "--all", "--xyz", allx, "--dump", alld)
check("frames: %d" % len(steps) in r.stdout, "--all: %s" % r.stdout)
lines, frames_seen = read(allx).splitlines(), 0
while lines:
    count = int(lines[0])
    head = dict(re.findall(r'(\w+)=("[^"]*"|\S+)', lines[1]))
    k = frames_seen
    check(int(head["step"]) == steps[k] and float(head["Time"]) == times[k], "--all xyz frame %d" % k)
    xyz = np.array([[float(x) for x in l.split()[1:4]] for l in lines[2:2 + count]])
    check(np.array_equal(xyz, pos[k].astype(np.float64)), "--all xyz frame %d positions" % k)
    lines = lines[2 + count:]
    frames_seen += 1
check(frames_seen == len(steps), "--all xyz: %d frames of %d" % (frames_seen, len(steps)))
check(read(alld).count("ITEM: TIMESTEP") == len(steps), "--all dump: frames")
run("import-lammps", alld, "--scene", scene, "-o", os.path.join(WORK, "alld.csv"), "--timestep", rev1)
check(read(os.path.join(WORK, "alld.csv")) == read(out["csv"]), "the dump's revolution-1 snapshot differs")
run("export", rundir, "--step", int(steps[3]), "--dump", os.path.join(WORK, "one.dump"), "--csv",
    os.path.join(WORK, "one.csv"))
run("import-lammps", os.path.join(WORK, "one.dump"), "--scene", scene, "-o", os.path.join(WORK, "oned.csv"))
check(read(os.path.join(WORK, "oned.csv")) == read(os.path.join(WORK, "one.csv")), "dump round trip")
run("export", rundir, "--all", "--csv", os.path.join(WORK, "x.csv"), status=1)

# MDAnalysis (Debian's 2.4, where installed), a reader of its own: the data
# file as topology, the dump as trajectory; it moves the box's low corner to
# the origin (in float32)
try:
    import warnings
    warnings.simplefilter("ignore")
    import MDAnalysis
except ImportError:
    MDAnalysis = None
    print("test_export_import: MDAnalysis not installed, its part skipped")
if MDAnalysis is not None:
    u = MDAnalysis.Universe(out["data"], alld, format="LAMMPSDUMP",
                            atom_style="id type diameter density x y z")
    check(u.atoms.n_atoms == n and u.trajectory.n_frames == len(steps), "MDAnalysis: %d atoms, %d frames"
          % (u.atoms.n_atoms, u.trajectory.n_frames))
    check(list(u.atoms.types) == [str(c + 1) for c in species], "MDAnalysis: types")
    for k, ts in enumerate(u.trajectory):
        check(ts.data.get("step") == steps[k], "MDAnalysis: frame %d step %s" % (k, ts.data.get("step")))
        # its shift is done in float32: to its rounding (2^-21 of |x| <= 8)
        check(np.allclose(ts.positions.astype(np.float64) - [4, 4, 0], pos[k], rtol=0, atol=4e-6),
              "MDAnalysis: frame %d positions" % k)
    u = MDAnalysis.Universe(out["data"], atom_style="id type diameter density x y z")
    check(np.array_equal(u.atoms.positions, pos[k1]), "MDAnalysis: the data file's positions")
    # its plain XYZ reader (name x y z, the rest of a row passed over)
    u = MDAnalysis.Universe(allx)
    check(u.trajectory.n_frames == len(steps) and list(u.atoms.names) == [names[c] for c in species],
          "MDAnalysis XYZ: frames, names")
    check(all(np.array_equal(ts.positions, pos[k]) for k, ts in enumerate(u.trajectory)),
          "MDAnalysis XYZ: positions")

# a run with no frames yet, and a drum at rest: refused by name; --step works
z_scene = w("still.scene", base.replace("\nomega = 2\n", "\nomega = 0\n"))
still = os.path.join(WORK, "still")
run("init", z_scene, still)
r = run("export", still, "--at", "last", "--csv", os.path.join(WORK, "x.csv"), status=2)
check("no frame recorded" in r.stderr and "still/output/run.h5" in r.stderr, "no frames: %s" % r.stderr)
run("advance", still, "--steps", "200")
r = run("export", still, "--at", "1", "--csv", os.path.join(WORK, "x.csv"), status=2)
check("omega is 0" in r.stderr and "still/scene.ini" in r.stderr, "omega = 0: %s" % r.stderr)
run("export", still, "--step", "200", "--csv", os.path.join(WORK, "still.csv"))
with h5py.File(os.path.join(still, "output", "run.h5"), "r") as f:
    k = list(f["particles/all/position/step"][...]).index(200)
    still_pos = f["particles/all/position/value"][k].astype(np.float64)
check(np.array_equal(parse_csv(os.path.join(WORK, "still.csv"))[1][:, 1:4], still_pos), "omega = 0 --step")

# run.h5 not rebuilt yet (stale: only the first segment), then missing: the
# frames come from the segments, the same values
index = os.path.join(rundir, "output", "run.h5")
second_segment = "seg-%012d-%012d.h5" % (rev1 + 1, rev1 + 250)
check(os.path.exists(os.path.join(rundir, "output", second_segment)), "no segment " + second_segment)
shutil.move(index, index + ".keep")
shutil.copy(first_index, index)
for label in ("stale run.h5", "no run.h5"):
    r = run("export", rundir, "--step", int(steps[last]), "--csv", os.path.join(WORK, "seg.csv"))
    check(second_segment in r.stdout, "%s: not read from the segment: %s"
          % (label, r.stdout))
    check_csv(os.path.join(WORK, "seg.csv"), frame(last), label)
    run("export", rundir, "--at", "1", "--csv", os.path.join(WORK, "seg1.csv"))
    check(read(os.path.join(WORK, "seg1.csv")) == read(out["csv"]), "%s: --at 1 differs" % label)
    if os.path.exists(index):
        os.unlink(index)
shutil.move(index + ".keep", index)

# ------------------------------------------------------------------ round trips

# the CSV as a scene's particles: the new run's step 0 is the frame
fill = "[fill]\nparticles = f1.csv\nseed = 1\n"
rt_scene = w("rt.scene", re.sub(r"\[fill\][^\[]*", fill, scene_text))
run("init", rt_scene, os.path.join(WORK, "rt"))
run("export", os.path.join(WORK, "rt"), "--csv", os.path.join(WORK, "rt.csv"))
check(read(os.path.join(WORK, "rt.csv")) == read(out["csv"]),
      "init from the exported frame does not give the frame's particles back")

# the LAMMPS data file imported: the same CSV, byte for byte
r = run("import-lammps", out["data"], "--scene", scene, "-o", os.path.join(WORK, "imp.csv"))
check(read(os.path.join(WORK, "imp.csv")) == read(out["csv"]), "import of the data file differs")
check("b 1" in r.stdout or re.search(r"\bb \d+", r.stdout), "import reports no species counts: %s" % r.stdout)

# a dump written here (radius, two snapshots, shuffled rows): the last one
fr = frame(k1)
order = list(range(n))
random.Random(3).shuffle(order)


def dump_snapshot(ts, p, v, rows=None):
    lines = ["ITEM: TIMESTEP", str(ts), "ITEM: NUMBER OF ATOMS", str(n),
             "ITEM: BOX BOUNDS ff ff ff", "-5 5", "-5 5", "-1 7",
             "ITEM: ATOMS id type radius x y z vx vy vz omegax omegay omegaz"]
    for i in (rows if rows is not None else order):
        lines.append("%d %d %r %r %r %r %r %r %r 0 0 0" % (ids[i] + 1, species[i] + 1, diameter[i] / 2,
                                                         *p[i], *v[i]))
    return "\n".join(lines) + "\n"


other = fr["pos"] * 0.5 + np.array([0, 0, 1.5])
dump = w("drum.dump", dump_snapshot(0, other, fr["vel"]) + dump_snapshot(1000, fr["pos"], fr["vel"]))
run("import-lammps", dump, "--scene", scene, "-o", os.path.join(WORK, "dump.csv"))
check(read(os.path.join(WORK, "dump.csv")) == read(out["csv"]), "import of the dump differs")
run("import-lammps", dump, "--scene", scene, "-o", os.path.join(WORK, "dump0.csv"), "--timestep", "0")
sp, v = parse_csv(os.path.join(WORK, "dump0.csv"))
check(np.array_equal(v[:, 1:4], other), "--timestep 0 does not pick the first snapshot")
r = run("import-lammps", dump, "--scene", scene, "-o", os.path.join(WORK, "x.csv"), "--timestep", "7",
        status=2)
check("timestep 7" in r.stderr, "a missing timestep: %s" % r.stderr)
# a truncated last snapshot is an error, not the previous snapshot
text = read(dump)
r = run("import-lammps", w("cut.dump", text[:len(text) - 40]), "--scene", scene, "-o",
        os.path.join(WORK, "x.csv"), status=2)
check("cut.dump" in r.stderr and "truncated" in r.stderr, "truncated dump: %s" % r.stderr)

# ---------------------------------------------------- types and the overlap report

hdr, _, sec, data_lines = parse_lammps_data(out["data"])


def data_file(name, atoms, natoms=None, ntypes=3, extra=""):
    body = ["made by test_export_import", "", "%d atoms" % (len(atoms) if natoms is None else natoms),
            "%d atom types" % ntypes, "-6 6 xlo xhi", "-6 6 ylo yhi", "-2 8 zlo zhi", extra,
            "Atoms # sphere", ""]
    body += [" ".join(str(x) for x in a) for a in atoms]
    return w(name, "\n".join(body) + "\n")


dens = 6 / math.pi
# a free particle, one touching the curved wall by 5% of d, one by 45%
# (init accepts up to 40 %: docs/scene.md)
atoms = [[1, 3, 1.0, dens, 0, 0, 3], [2, 3, 1.0, dens, 3.55, 0, 3], [3, 3, 1.0, dens, 0, -3.95, 3]]
ov = data_file("ov.data", atoms)
r = run("import-lammps", ov, "--scene", scene, "-o", os.path.join(WORK, "ov.csv"), status=2)
check("2 particle(s) overlap" in r.stderr and "ids: 2 3" in r.stderr and "1 of them" in r.stderr
      and "ids: 3" in r.stderr, "overlap report: %s" % r.stderr)
check(not os.path.exists(os.path.join(WORK, "ov.csv")), "a refused import wrote its CSV")
r = run("import-lammps", ov, "--scene", scene, "-o", os.path.join(WORK, "ov.csv"), "--overlap", "drop")
sp, v = parse_csv(os.path.join(WORK, "ov.csv"))
check(len(sp) == 1 and v[0, 1] == 0 and "dropped the 2" in r.stdout, "--overlap drop: %s" % r.stdout)
ov2 = data_file("ov2.data", atoms[:2])
r = run("import-lammps", ov2, "--scene", scene, "-o", os.path.join(WORK, "ov2.csv"))
check("1 particle(s) overlap" in r.stdout and "ids: 2" in r.stdout, "kept overlap: %s" % r.stdout)
check(len(parse_csv(os.path.join(WORK, "ov2.csv"))[0]) == 2, "keep kept the slight overlap")
run("import-lammps", ov2, "--scene", scene, "-o", os.path.join(WORK, "x.csv"), "--overlap", "refuse",
    status=2)
# an end plate
r = run("import-lammps", data_file("pl.data", [[7, 1, 2.0, dens, 0, 0, 0.95]]), "--scene", scene,
        "-o", os.path.join(WORK, "x.csv"))
check("end plate z = 0 1" in r.stdout and "ids: 7" in r.stdout, "plate overlap: %s" % r.stdout)

# types: beyond the scene's species refused by name; --types maps them
t4 = data_file("t4.data", [[1, 4, 1.0, dens, 0, 0, 3]], ntypes=4)
r = run("import-lammps", t4, "--scene", scene, "-o", os.path.join(WORK, "x.csv"), status=2)
check("t4.data:" in r.stderr and "unknown type 4" in r.stderr, "unknown type: %s" % r.stderr)
run("import-lammps", t4, "--scene", scene, "-o", os.path.join(WORK, "t4.csv"), "--types", "4=m")
check(parse_csv(os.path.join(WORK, "t4.csv"))[0] == ["m"], "--types 4=m")
run("import-lammps", t4, "--scene", scene, "-o", os.path.join(WORK, "x.csv"), "--types", "4=q", status=1)
lab = data_file("lab.data", [[1, 1, 1.0, dens, 0, 0, 3]], ntypes=1, extra="Atom Type Labels\n\n1 s\n")
run("import-lammps", lab, "--scene", scene, "-o", os.path.join(WORK, "lab.csv"))
check(parse_csv(os.path.join(WORK, "lab.csv"))[0] == ["s"], "Atom Type Labels not used")

# lying counts, coincident particles, another atom_style
for natoms in (2, 4):
    r = run("import-lammps", data_file("lie.data", atoms[:1] + [[2, 3, 1.0, dens, 1, 1, 3],
                                                                [3, 3, 1.0, dens, -1, 1, 3]],
                                       natoms=natoms), "--scene", scene, "-o", os.path.join(WORK, "x.csv"),
            status=2)
    check("lie.data:" in r.stderr and "says %d atoms" % natoms in r.stderr, "lying count: %s" % r.stderr)
r = run("import-lammps", data_file("co.data", [[1, 3, 1.0, dens, 0, 0, 3], [9, 3, 1.0, dens, 0, 0.01, 3]]),
        "--scene", scene, "-o", os.path.join(WORK, "x.csv"), status=2)
check("coincides" in r.stderr and "atom 9" in r.stderr, "coincident particles: %s" % r.stderr)
check(not os.path.exists(os.path.join(WORK, "x.csv")), "a refused import left its CSV")
txt = read(data_file("at.data", atoms[:1])).replace("Atoms # sphere", "Atoms # atomic")
r = run("import-lammps", w("at.data", txt), "--scene", scene, "-o", os.path.join(WORK, "x.csv"), status=2)
check("atom_style sphere" in r.stderr, "another atom_style: %s" % r.stderr)
import gzip
with gzip.open(os.path.join(WORK, "f1.data.gz"), "wb") as f:
    f.write(read(out["data"]).encode())
r = run("import-lammps", os.path.join(WORK, "f1.data.gz"), "--scene", scene, "-o", os.path.join(WORK, "x.csv"),
        status=2)
check("f1.data.gz: gzip-compressed" in r.stderr, "a gzip file: %s" % r.stderr)
run("import-lammps", os.path.join(WORK, "nowhere.data"), "--scene", scene, "-o",
    os.path.join(WORK, "x.csv"), status=3)
run("import-lammps", out["data"], "--scene", scene, status=1)

# bench/lammps/state2data.py takes the exported data file (dt from its header)
# and writes what it writes from the CSV with dt given by hand
tool = os.path.join(SRC, "bench", "lammps", "state2data.py")
for args, d in (([out["data"]], "s2d-data"), ([out["csv"], repr(dt)], "s2d-csv")):
    r = subprocess.run([sys.executable, tool, scene] + args + [os.path.join(WORK, d)],
                       capture_output=True, text=True)
    check(r.returncode == 0, "state2data %s: %s" % (args, r.stderr))
for f_ in ("drum.data", "drum.vars", "pair-granular.lmp", "model.lmp"):
    check(read(os.path.join(WORK, "s2d-data", f_)) == read(os.path.join(WORK, "s2d-csv", f_)),
          "state2data from the data file differs in " + f_)
check(("variable dt equal %r" % dt) in read(os.path.join(WORK, "s2d-data", "drum.vars")),
      "state2data: dt not taken from the data file")
txt = read(out["data"]).replace("# dt = ", "# dt: ")
r = subprocess.run([sys.executable, tool, scene, w("nodt.data", txt), os.path.join(WORK, "s2d-x")],
                   capture_output=True, text=True)
check(r.returncode == 2 and "nodt.data" in r.stderr, "state2data without dt: %s" % r.stderr)

# LAMMPS itself (Debian's lammps, where installed): the input snippet reads
# the data file; LAMMPS's own write_data and dump of it import back to the
# frame's CSV, byte for byte
lmp = shutil.which("lmp")
if lmp is None:
    print("test_export_import: lmp not installed, the LAMMPS part skipped")
else:
    w("rt.lmp", "include f1.in\npair_style zero 3.0\npair_coeff * *\nfix integrate all nve/sphere\n"
      "dump d all custom 1 lmp.dump id type diameter x y z vx vy vz omegax omegay omegaz\n"
      "dump_modify d format float %.17g sort id\nrun 0\nwrite_data lmp.data nocoeff\n")
    r = subprocess.run([lmp, "-in", "rt.lmp", "-log", "none", "-nocite", "-screen", "none"], cwd=WORK,
                       capture_output=True, text=True, stdin=subprocess.DEVNULL)
    check(r.returncode == 0, "lmp on the exported data file: %s%s" % (r.stdout[-2000:], r.stderr[-2000:]))
    for f_ in ("lmp.data", "lmp.dump"):
        run("import-lammps", os.path.join(WORK, f_), "--scene", scene, "-o", os.path.join(WORK, f_ + ".csv"))
        check(read(os.path.join(WORK, f_ + ".csv")) == read(out["csv"]),
              "LAMMPS's %s of the exported frame does not import to the frame's CSV" % f_)
    # the bench's deck on state2data.py's translation of the exported file
    deck = os.path.join(SRC, "bench", "lammps", "in.drum")
    r = subprocess.run([lmp, "-in", deck, "-var", "here", os.path.dirname(deck), "-var", "dir",
                        os.path.join(WORK, "s2d-data"), "-var", "steps", "100", "-log", "none", "-nocite"],
                       cwd=WORK, capture_output=True, text=True, stdin=subprocess.DEVNULL)
    thermo = re.findall(r"^\s+100\s+(\d+)\s", r.stdout, re.M)
    check(r.returncode == 0 and thermo == [str(n)], "in.drum on the exported state: %s" % r.stdout[-1500:])

# ------------------------------------------------- fuzz-like: truncated, garbled


def fuzz_one(path, what):
    r = subprocess.run([TUMBLER, "import-lammps", path, "--scene", scene, "-o",
                        os.path.join(WORK, "fz.csv")], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    err = r.stderr.decode(errors="replace")
    check(r.returncode in (0, 2), "%s: exit %d (a crash?): %s" % (what, r.returncode, err[-800:]))
    check("Sanitizer" not in err and "runtime error" not in err, "%s: %s" % (what, err[-800:]))
    if r.returncode == 2:
        check(err.startswith("tumbler: ") or os.path.basename(path) in err, "%s: message %s" % (what, err))
        check(os.path.basename(path) in err or "fz.csv" in err, "%s: the message names no file: %s"
              % (what, err))


rng = random.Random(16)
for src_path in (out["data"], dump, os.path.join(WORK, "one.dump")):
    blob = open(src_path, "rb").read()
    cuts = sorted(set(rng.randrange(len(blob)) for _ in range(60)) | {0, 1, len(blob) // 2})
    for c in cuts:
        p = os.path.join(WORK, "fz.in")
        open(p, "wb").write(blob[:c])
        fuzz_one(p, "%s cut at %d" % (os.path.basename(src_path), c))
    for trial in range(60):
        b = bytearray(blob)
        for _ in range(rng.randrange(1, 6)):
            kind = rng.randrange(4)
            i = rng.randrange(len(b))
            if kind == 0:
                b[i] = rng.randrange(256)
            elif kind == 1:
                b[i:i] = rng.choice([b"\0", b"#", b"nan", b"1e999", b"-", b"\n", b" 9 ", b"ITEM: "])
            elif kind == 2:
                j = b.find(b"\n", i)
                del b[i:j if j > 0 else len(b)]
            else:
                j = b.find(b"\n", i)
                line_end = j if j > 0 else len(b)
                b[i:i] = b[i:line_end]
        p = os.path.join(WORK, "fz.in")
        open(p, "wb").write(bytes(b))
        fuzz_one(p, "%s garbled #%d" % (os.path.basename(src_path), trial))

print("test_export_import: %d checks passed" % checks)
