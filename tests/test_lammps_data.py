"""bench/lammps/state2data.py translates a scene and a state into LAMMPS
input with the values MODEL.md asks for, and refuses bad input by name:

- the data file's density makes LAMMPS's mass (pi/6) d^3 rho equal d^3;
- pair_style granular: x_gamma_t = gamma_s / gamma_n and mu per type pair,
  the lower of the two species unless [pair A B] overrides, cutoff the sum
  of the two types' largest radii; gran/hooke/history: dampings per unit
  m_eff of the most numerous species;
- one curved-wall fix per species with its own law, smooth end plates;
- a CSV with an unknown species exits 2 naming file and line.

Then, if LAMMPS (`lmp`) is installed (otherwise exit 77, skipped), a known
answer of the LAMMPS drum: in a drum at rest (omega = 0), a particle of
diameter 1 and one of diameter 2 come to rest on the bottom with the wall
overlap m g / k_n (0.005 and 0.04 for m = d^3, g = 5, k_n = 1000; gamma_n =
50 damps the big one's bounce by e^-37 over the run), so the sum of m g y
and the outermost rho + a are known to 1e-6.

Environment (set by ctest): SRC (the source tree), WORK (a scratch folder).
"""
import math
import os
import re
import shutil
import subprocess
import sys


def fail(msg):
    print("test_lammps_data: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


src, work = os.environ["SRC"], os.environ["WORK"]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
tool = os.path.join(src, "bench", "lammps", "state2data.py")

R, L = 6.0, 10.0
scene = f"""[drum]
length = {L}
diameter = {2 * R}
omega = 0
gravity = 5
[contact]
kn = 1000
gamma_n = 50
kg = 500
[species big]
diameter = 2.0
gamma_s = 10
mu = 0.5
[species mid]
diameter = 1.5
gamma_s = 6
mu = 0.3
[species small]
diameter = 1.0
gamma_s = 2
mu = 0.1   ; inline comment
[pair big mid]
mu = 0.4
"""
# resting just above the bottom of the drum, far apart along z
state = ("species,d,x,y,z,vx,vy,vz,wx,wy,wz\n"
         f"small,1.0,0,{-(R - 0.5 - 0.01)!r},3,0,0,0,0,0,0\n"
         f"big,2.0,0,{-(R - 1.0 - 0.01)!r},7,0,0,0,0,0,0\n")
with open(os.path.join(work, "scene.ini"), "w") as f:
    f.write(scene)
with open(os.path.join(work, "state.csv"), "w") as f:
    f.write(state)
out = os.path.join(work, "lmp")


def run_tool(csv_path):
    return subprocess.run([sys.executable, tool, os.path.join(work, "scene.ini"), csv_path,
                           "0.002", out], capture_output=True, text=True)


r = run_tool(os.path.join(work, "state.csv"))
if r.returncode != 0:
    fail(f"state2data exited {r.returncode}: {r.stderr}")


def read(name):
    with open(os.path.join(out, name)) as f:
        return f.read()


# data file: types in the scene's order, density 6/pi
atoms_section = read("drum.data").split("Atoms # sphere")[1].split("Velocities")[0]
atoms = re.findall(r"^(\d+) (\d+) (\S+) (\S+) (\S+) (\S+) (\S+)$", atoms_section, re.M)
if [(a[1], a[2]) for a in atoms] != [("3", "1.0"), ("1", "2.0")]:
    fail(f"atoms, types, diameters: {atoms}")
for a in atoms:
    d, rho = float(a[2]), float(a[3])
    m = math.pi / 6.0 * d ** 3 * rho
    if abs(m - d ** 3) > 1e-14 * d ** 3:
        fail(f"LAMMPS mass of d = {d}: {m!r}, MODEL.md's d^3 = {d ** 3}")

# pair_style granular: x = gamma_s / gamma_n, mu, cutoff per type pair
rmax = {1: 1.0, 2: 0.0, 3: 0.5}  # mid has no particle here: radius 0
expect = {(1, 1): (10, 0.5), (1, 2): (6, 0.4), (1, 3): (2, 0.1),
          (2, 2): (6, 0.3), (2, 3): (2, 0.1), (3, 3): (2, 0.1)}
coeffs = re.findall(r"^pair_coeff (\d) (\d) hooke 1000\.0 50\.0 tangential linear_history "
                    r"500\.0 (\S+) (\S+) damping velocity cutoff (\S+)$", read("pair-granular.lmp"), re.M)
if len(coeffs) != 6:
    fail(f"pair-granular.lmp: {len(coeffs)} pair_coeff lines of the expected form, not 6")
for i, j, x, mu, cut in coeffs:
    gs, mu_want = expect[(int(i), int(j))]
    if float(x) != gs / 50.0 or float(mu) != mu_want or float(cut) != rmax[int(i)] + rmax[int(j)]:
        fail(f"pair {i} {j}: x {x} mu {mu} cutoff {cut}, want {gs / 50.0} {mu_want} "
             f"{rmax[int(i)] + rmax[int(j)]}")

# gran/hooke/history: one law, dampings per unit m_eff; big and small tie at
# one particle each, the first of them (big, m = 8, m_eff = 4) is taken
hooke = re.search(r"^pair_style gran/hooke/history (\S+) (\S+) (\S+) (\S+) (\S+) 1$",
                  read("pair-hooke.lmp"), re.M)
if not hooke or [float(v) for v in hooke.groups()] != [1000.0, 500.0, 50.0 / 4.0, 10.0 / 4.0, 0.5]:
    fail(f"pair-hooke.lmp: {hooke and hooke.groups()}, want 1000 500 12.5 2.5 0.5")

# walls: one rough-wall fix per species with its own law; smooth end plates
model = read("model.lmp")
for t, x, mu in ((1, 0.2, 0.5), (2, 0.12, 0.3), (3, 0.04, 0.1)):
    want = (f"fix wall{t} t{t} wall/gran/region granular hooke 1000.0 50.0 tangential "
            f"linear_history 500.0 {x!r} {mu!r} damping velocity region drum")
    if want not in model:
        fail(f"model.lmp lacks: {want}")
if "tangential linear_nohistory 0.0 0.0 damping velocity zplane 0.0 ${L}" not in model:
    fail("model.lmp: end plates are not frictionless zplane walls at 0 and L")

# bad input: named by file and line, exit 2
with open(os.path.join(work, "bad.csv"), "w") as f:
    f.write(state + "huge,1,0,0,5,0,0,0,0,0,0\n")
r = run_tool(os.path.join(work, "bad.csv"))
if r.returncode != 2 or "bad.csv:4: species 'huge' is not in the scene" not in r.stderr:
    fail(f"unknown species: exit {r.returncode}, {r.stderr!r}")

lmp = shutil.which("lmp")
if lmp is None:
    print("test_lammps_data: lmp not installed, LAMMPS part skipped")
    sys.exit(77)
r = run_tool(os.path.join(work, "state.csv"))  # the bad run may have left partial files
deck = os.path.join(src, "bench", "lammps", "in.drum")
r = subprocess.run([lmp, "-in", deck, "-var", "here", os.path.dirname(deck), "-var", "dir", out,
                    "-var", "steps", "6000", "-log", "none", "-nocite"],
                   capture_output=True, text=True, cwd=work, stdin=subprocess.DEVNULL)
if r.returncode != 0:
    fail(f"lmp exited {r.returncode}: {r.stdout[-2000:]}{r.stderr[-2000:]}")
lines = r.stdout.splitlines()
try:
    last = lines[lines.index(next(s for s in lines if s.startswith("Step Atoms c_ke"))) + 2].split()
except (StopIteration, IndexError):
    fail("no thermo output: " + r.stdout[-2000:])
atoms_n, ke, rke, pe, rout = int(last[1]), float(last[2]), float(last[3]), float(last[4]), float(last[5])
g, kn = 5.0, 1000.0
y_small = -(R - 0.5 + 1.0 * g / kn)
y_big = -(R - 1.0 + 8.0 * g / kn)
pe_want = g * (1.0 * y_small + 8.0 * y_big)
if atoms_n != 2 or ke > 1e-9 or rke > 1e-9:
    fail(f"at rest: atoms {atoms_n}, kinetic {ke}, rotational {rke}")
if abs(pe - pe_want) > 1e-6 or abs(rout - (R + 8.0 * g / kn)) > 1e-6:
    fail(f"resting on the wall: sum m g y {pe!r} (want {pe_want!r}), "
         f"outermost rho + a {rout!r} (want {R + 8.0 * g / kn!r})")
print(f"test_lammps_data: ok (sum m g y {pe:.9g}, want {pe_want:.9g}; outermost {rout:.9g})")
