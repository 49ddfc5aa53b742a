"""The engine's JSON records through the real CLI (docs/json.md), read with
Python's json, not with anything of the engine's:
- info --json says what the human-readable info says (step, time, the
  revolutions "K of T", N per species, dt, the energies, the state hash,
  the checkpoint), and the scene's values as Python's configparser reads
  runs/demo.scene; revolutions is time omega / 2 pi; with omega = 0 the
  revolutions are null where info says "revolutions: 0 (omega = 0)";
- a run folder whose name holds a quote, a backslash, a newline and a byte
  that is not UTF-8 still gives valid JSON (the byte as U+FFFD);
- advance --json ends stdout with the closing record whatever the outcome:
  advanced (steps, revolutions from/to, the requested target, rate and
  residual equal to the done line's), nothing-to-do, stopped (--max-wall),
  busy (RUNDIR/lock held), refused (a target beyond 2^53 steps), failed (the
  scene's physics changed), each with the exit status it exits with;
- the progress line shows the request's target, not the scene's: --revs 1
  from revolution 1 of a 3-revolution scene says "of 2" on every line."""
import configparser
import fcntl
import json
import math
import os
import re
import shutil
import subprocess
import sys

TUMBLER = os.environ["TUMBLER"]
SRC = os.environ["SRC"]
WORK = os.environ["WORK"]
shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)
checks = failures = 0


def check(cond, msg):
    global checks, failures
    checks += 1
    if not cond:
        failures += 1
        print("FAIL: %s" % msg, file=sys.stderr)


def run(*args):
    return subprocess.run([TUMBLER] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def text(r):
    return r.stdout.decode("utf-8", "replace")


def info_json(rundir):
    r = run("info", "--json", rundir)
    check(r.returncode == 0, "info --json %r exited %d: %s" % (rundir, r.returncode, r.stderr))
    lines = r.stdout.decode("utf-8").splitlines()
    check(len(lines) == 1, "info --json printed %d lines" % len(lines))
    return json.loads(lines[0])


def record(r, status, outcome):
    """The closing record: the last line of stdout."""
    check(r.returncode == status, "advance exited %d, expected %d: %s" % (r.returncode, status, r.stderr))
    lines = r.stdout.decode("utf-8").splitlines()
    try:
        rec = json.loads(lines[-1])
    except (IndexError, ValueError) as e:
        check(False, "no JSON closing record (%s) in %r" % (e, lines[-3:]))
        return {}
    check(rec.get("format") == "tumbler-advance" and rec.get("format_version") == 1, "record format %r" % rec)
    check(rec.get("outcome") == outcome, "outcome %r, expected %r" % (rec.get("outcome"), outcome))
    check(rec.get("exit_status") == status, "exit_status %r, expected %d" % (rec.get("exit_status"), status))
    return rec


# the demo scene turned faster: ~1500 steps a revolution, 3 revolutions
scene_text = open(os.path.join(SRC, "runs", "demo.scene")).read()
scene_text = re.sub(r"(?m)^omega = .*$", "omega = 2.0", scene_text)
scene_text = re.sub(r"(?m)^revolutions = .*$", "revolutions = 3", scene_text)
scene = os.path.join(WORK, "small.scene")
open(scene, "w").write(scene_text)
rd = os.path.join(WORK, "run")
r = run("init", scene, rd)
check(r.returncode == 0, "init: %s" % r.stderr)

# --- advance --json: advanced
r = run("advance", rd, "--to-rev", "1", "--threads", "1", "--json")
rec = record(r, 0, "advanced")
out = text(r)
done = [l for l in out.splitlines() if l.startswith("done:")]
check(len(done) == 1, "no done line: %r" % out[-500:])
check(rec["request"] == {"option": "--to-rev", "value": 1}, "request %r" % rec["request"])
check(rec["step_from"] == 0 and rec["steps"] == rec["step_to"] > 0, "steps %r" % rec)
check(rec["target_step"] == rec["step_to"], "target_step %r, step_to %r" % (rec["target_step"], rec["step_to"]))
check(rec["revolutions_done_from"] == 0 and rec["revolutions_done_to"] == 1, "revolutions done %r" % rec)
check(rec["revolutions_from"] == 0.0 and 1.0 <= rec["revolutions_to"] < 1.002, "revolutions %r" % rec)
check(rec["target_revolutions"] == rec["revolutions_to"] and rec["scene_revolutions"] == 3, "target %r" % rec)
check(rec["checkpoint"] and rec["checkpoint"].endswith("ckpt-%012d.h5" % rec["step_to"]), "checkpoint %r" % rec)
check(rec["checkpoint_from"].endswith("ckpt-000000000000.h5"), "checkpoint_from %r" % rec["checkpoint_from"])
check(rec["error"] is None and rec["stop_reason"] is None, "error/stop %r" % rec)
m = re.search(r"steps (\d+)\.\.(\d+),.* ([^ ]+) particle-steps/s, threads (\d+), max overlap ([^ ]+) d, "
              r"energy residual ([^ ]+) \(dE ([^,]+), wall work ([^,]+), dissipated ([^,]+), growth ([^;]+);"
              r".*list builds (\d+)", done[0] if done else "")
check(m is not None, "done line not understood: %r" % done)
if m:
    eb = rec["energy_balance"]
    check((int(m.group(1)), int(m.group(2))) == (rec["step_from"], rec["step_to"]), "done line steps")
    check(m.group(3) == "%.4g" % rec["particle_steps_per_second"], "rate %s vs %r" % (m.group(3), rec))
    check(m.group(6) == "%.3e" % eb["residual"], "residual %s vs %r" % (m.group(6), eb["residual"]))
    check(m.group(5) == "%.4g" % rec["max_overlap"], "max overlap %s vs %r" % (m.group(5), rec["max_overlap"]))
    for g, k in ((7, "delta"), (8, "wall_work"), (9, "dissipated"), (10, "growth")):
        check(m.group(g) == "%.6g" % eb[k], "%s: %s vs %r" % (k, m.group(g), eb[k]))
    check(int(m.group(11)) == rec["list_builds"] and rec["threads"] == int(m.group(4)), "builds/threads")
    total = lambda e: e["kinetic"] + e["rotational"] + e["potential"] + e["elastic"]
    check(math.isclose(eb["delta"], total(eb["end"]) - total(eb["start"]), rel_tol=1e-12, abs_tol=1e-9),
          "delta is not end - start: %r" % eb)
    resid = (eb["delta"] - eb["wall_work"] - eb["growth"] + eb["dissipated"]) / eb["scale"]
    check(math.isclose(resid, eb["residual"], rel_tol=1e-9, abs_tol=1e-12), "residual %r vs %r" % (resid, eb))

# --- info --json against info
human = text(run("info", rd))
info = info_json(rd)
h = dict(l.split(": ", 1) for l in human.splitlines() if ": " in l)
check(info["format"] == "tumbler-info" and info["format_version"] == 1, "info format %r" % info.get("format"))
check(info["checkpoint"] == h["checkpoint"] == rec["checkpoint"], "checkpoint %r / %r" % (info["checkpoint"], h))
check(str(info["step"]) == h["step"] and info["step"] == rec["step_to"], "step %r vs %r" % (info["step"], h["step"]))
check("%.10g" % info["time"] == h["time"], "time %r vs %r" % (info["time"], h["time"]))
check(info["time"] == info["step"] * info["dt"], "time is not step dt")
check("%.10g" % info["dt"] == h["dt"], "dt %r vs %r" % (info["dt"], h["dt"]))
check(h["revolutions"] == "%d of %d" % (info["revolutions_done"], info["revolutions_target"]),
      "revolutions %r vs %r" % (h["revolutions"], info))
check(info["revolutions"] == info["time"] * 2.0 / (2 * math.pi), "exact revolutions %r" % info["revolutions"])
check(info["revolution_period"] == 2 * math.pi / 2.0, "period %r" % info["revolution_period"])
counts = re.findall(r"  (\S+) (\d+)", h["N"])
check(h["N"].split()[0] == str(info["n"]), "N %r vs %r" % (h["N"], info["n"]))
check([(c["name"], c["count"]) for c in info["species"]] == [(a, int(b)) for a, b in counts],
      "species %r vs %r" % (info["species"], counts))
check(sum(c["count"] for c in info["species"]) == info["n"], "counts do not add up to n")
e = re.match(r"kinetic (\S+) rotational (\S+) potential (\S+) elastic (\S+)$", h["energy"])
check(e and [("%.10g" % info["energy"][k]) for k in ("kinetic", "rotational", "potential", "elastic")]
      == list(e.groups()), "energy %r vs %r" % (info["energy"], h["energy"]))
check(info["state_hash"] == h["state-hash"], "state hash %r vs %r" % (info["state_hash"], h["state-hash"]))
check(isinstance(info["time"], float) and isinstance(info["scene"]["drum"]["length"], float),
      "doubles must read as floats")

# the scene's values as configparser reads the scene
ini = configparser.ConfigParser(inline_comment_prefixes=(";", "#"))
ini.read_string(scene_text)
sc = info["scene"]
check(sc["file"] == os.path.join(rd, "scene.ini"), "scene file %r" % sc["file"])
for k in ("length", "diameter", "omega", "gravity"):
    check(sc["drum"][k] == float(ini["drum"][k]), "drum %s: %r vs %r" % (k, sc["drum"][k], ini["drum"][k]))
for k in ("wall", "end_plates"):
    check(sc["drum"][k] == ini["drum"][k], "drum %s: %r" % (k, sc["drum"][k]))
for k in ("kn", "gamma_n", "kg", "history_reset"):
    check(sc["contact"][k] == float(ini["contact"][k]), "contact %s: %r" % (k, sc["contact"][k]))
check(sc["contact"]["friction_cap"] == ini["contact"].get("friction_cap", "each"),
      "contact friction_cap: %r" % sc["contact"].get("friction_cap"))
names = [s.split()[1] for s in ini.sections() if s.startswith("species ")]
check([s["name"] for s in sc["species"]] == names, "species %r vs %r" % (sc["species"], names))
for sp in sc["species"]:
    sec = ini["species " + sp["name"]]
    for k in ("diameter", "spread", "gamma_s", "mu"):
        check(sp[k] == float(sec[k]), "species %s %s: %r vs %r" % (sp["name"], k, sp[k], sec[k]))
    check(math.isclose(sp["volume_share"], 1.0 / len(names)), "volume share %r" % sp["volume_share"])
check(len(sc["pairs"]) == len(names) * (len(names) + 1) // 2, "pairs %r" % sc["pairs"])
for k in ("lattice_density", "initial_speed", "grow_time"):
    check(sc["fill"][k] == float(ini["fill"][k]), "fill %s: %r" % (k, sc["fill"][k]))
check(sc["fill"]["seed"] == int(ini["fill"]["seed"]) and sc["fill"]["particles"] is None, "fill %r" % sc["fill"])
check(sc["run"]["revolutions"] == int(ini["run"]["revolutions"]) == info["revolutions_target"], "run %r" % sc["run"])
check(sc["run"]["dt_auto"] is True and sc["run"]["dt"] == info["dt"], "dt %r" % sc["run"])
check(sc["run"]["integrator"] == "verlet" and sc["run"]["damping_velocity"] == "predicted", "run %r" % sc["run"])
for k in ("profile_every_steps", "frame_every_steps"):
    check(sc["output"][k] == int(ini["output"][k]), "output %s: %r" % (k, sc["output"][k]))
check(re.fullmatch(r"[0-9a-f]{32}", sc["physics_hash"]) is not None, "physics hash %r" % sc["physics_hash"])

# --- the progress line: --revs 1 from revolution 1 ends at 2, not at the scene's 3
r = run("advance", rd, "--revs", "1", "--threads", "1", "--progress", "0", "--json")
rec = record(r, 0, "advanced")
prog = [l for l in text(r).splitlines() if l.startswith("progress:")]
check(len(prog) == rec["steps"], "--progress 0: %d progress lines for %d steps" % (len(prog), rec["steps"]))
check(prog and all(" of 2, " in l for l in prog), "progress lines do not end at revolution 2: %r" % prog[-1:])
last = "progress: step %d of %d (100.0%%), rev 2.00 of 2," % (rec["step_to"], rec["target_step"])
check(prog and prog[-1].startswith(last), "last progress line %r, expected %r" % (prog[-1:], last))
check(rec["revolutions_done_from"] == 1 and rec["revolutions_done_to"] == 2 and
      math.floor(rec["target_revolutions"]) == 2, "--revs 1 from 1: %r" % rec)

# --- nothing to do
r = run("advance", rd, "--to-rev", "2", "--json")
rec = record(r, 0, "nothing-to-do")
check(rec["steps"] == 0 and rec["particle_steps_per_second"] is None and rec["energy_balance"] is None,
      "nothing-to-do record %r" % rec)
check(rec["step_from"] == rec["step_to"] == info_json(rd)["step"], "nothing-to-do steps %r" % rec)

# --- stopped early (--max-wall below what a checkpoint write keeps free)
r = run("advance", rd, "--revs", "1", "--threads", "1", "--max-wall", "0.001", "--json")
rec = record(r, 5, "stopped")
check(rec["stop_reason"] == "max-wall" and 0 < rec["steps"] and rec["step_to"] < rec["target_step"],
      "stopped record %r" % rec)
check(rec["checkpoint"] == info_json(rd)["checkpoint"], "stopped: checkpoint %r" % rec["checkpoint"])

# --- busy: another holder of RUNDIR/lock
with open(os.path.join(rd, "lock"), "a") as lk:
    fcntl.flock(lk, fcntl.LOCK_EX | fcntl.LOCK_NB)
    r = run("advance", rd, "--revs", "1", "--json")
    rec = record(r, 75, "busy")
    check(rec["error"] and "busy" in rec["error"] and rec["step_from"] is None, "busy record %r" % rec)

# --- refused: beyond 2^53 steps
r = run("advance", rd, "--to-step", str(2 ** 53 + 1), "--json")
rec = record(r, 1, "refused")
check(rec["error"] and "2^53" in rec["error"] and rec["target_step"] is None, "refused record %r" % rec)

# --- failed: the scene's physics changed
changed = os.path.join(WORK, "changed")
shutil.copytree(rd, changed)
ini_text = open(os.path.join(changed, "scene.ini")).read()
open(os.path.join(changed, "scene.ini"), "w").write(ini_text.replace("kn = 1000", "kn = 1001"))
r = run("advance", changed, "--revs", "1", "--json")
rec = record(r, 2, "failed")
check(rec["error"] and rec["error"] in r.stderr.decode(), "failed: error %r not the message %r" % (rec["error"], r.stderr))
check(run("info", "--json", changed).returncode == 2 and run("info", "--json", changed).stdout == b"",
      "info --json of a refused run prints something or exits 0")

# --- a run folder with a quote, a backslash, a newline and a byte that is not UTF-8
odd = os.path.join(WORK.encode(), b'q"uo\\te\nline\xff')
shutil.copytree(rd.encode(), odd)
r = subprocess.run([TUMBLER.encode(), b"info", b"--json", odd], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
check(r.returncode == 0, "info --json of an odd folder name: %s" % r.stderr)
try:
    o = json.loads(r.stdout.decode("utf-8"))
    check(o["rundir"] == odd.decode("utf-8", "replace"), "odd rundir %r" % o["rundir"])
    check(o["state_hash"] == info_json(rd)["state_hash"], "the copy has another hash")
except (UnicodeDecodeError, ValueError) as e:
    check(False, "odd folder name: not JSON: %s: %r" % (e, r.stdout[:200]))

# --- omega = 0: revolutions undefined
still = os.path.join(WORK, "still.scene")
open(still, "w").write(re.sub(r"(?m)^omega = .*$", "omega = 0", scene_text))
rs = os.path.join(WORK, "still")
check(run("init", still, rs).returncode == 0, "init omega = 0")
o = info_json(rs)
check("revolutions: 0 (omega = 0)" in text(run("info", rs)), "info with omega = 0")
check(o["revolutions"] is None and o["revolutions_done"] is None and o["revolution_period"] is None
      and o["target_step"] is None and o["scene"]["drum"]["omega"] == 0.0, "omega = 0: %r" % o)

print("test_engine_json: %d checks, %d failed" % (checks, failures))
print("%d passed, %d failed" % (checks - failures, failures))
sys.exit(1 if failures else 0)
