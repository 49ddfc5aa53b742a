#!/usr/bin/env python3
"""Translate a tumbler run into LAMMPS input: the particles as a data file
and the scene's contact law as LAMMPS commands.

    state2data.py SCENE DATA OUTDIR
    state2data.py SCENE CSV DT OUTDIR

SCENE: the run's scene.ini; DATA: `tumbler export RUNDIR --lammps` output
(a LAMMPS data file whose header comment carries the run's dt and types);
or CSV: `tumbler export RUNDIR --csv` output with DT, the run's time step
(`tumbler info`, line "dt:"). Writes into OUTDIR:

  drum.data            atom_style sphere, types in the scene's species order,
                       density 6/pi so that LAMMPS's m = (pi/6) d^3 rho = d^3
  drum.vars            the drum, the time step and the largest diameter
  pair-granular.lmp    pair_style granular, per-type-pair hooke + linear_history
  pair-hooke.lmp       pair_style gran/hooke/history (one global law)
  model.lmp            the rotating curved wall (one fix per species), the
                       smooth end plates, gravity, fix nve/sphere

How each LAMMPS term maps onto MODEL.md, and where it differs:
docs/performance.md, "LAMMPS baseline".
"""
import configparser
import csv
import math
import os
import sys


class InputError(Exception):
    pass


def number(cfg, path, section, key, default=None):
    if not cfg.has_option(section, key):
        if default is None:
            raise InputError(f"{path}: [{section}] {key}: missing")
        return default
    text = cfg.get(section, key)
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{path}: [{section}] {key}: not a number: {text!r}") from None
    if not math.isfinite(value):
        raise InputError(f"{path}: [{section}] {key}: not finite: {text!r}")
    return value


def read_scene(path):
    cfg = configparser.ConfigParser(inline_comment_prefixes=(";", "#"), strict=True)
    try:
        with open(path, encoding="utf-8") as f:
            cfg.read_file(f)
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror}") from None
    except configparser.Error as e:
        raise InputError(f"{path}: {e}") from None
    for section in ("drum", "contact"):
        if not cfg.has_section(section):
            raise InputError(f"{path}: [{section}]: missing section")
    scene = {
        "L": number(cfg, path, "drum", "length"),
        "R": 0.5 * number(cfg, path, "drum", "diameter"),
        "omega": number(cfg, path, "drum", "omega"),
        "g": number(cfg, path, "drum", "gravity"),
        "kn": number(cfg, path, "contact", "kn"),
        "gamma_n": number(cfg, path, "contact", "gamma_n"),
        "kg": number(cfg, path, "contact", "kg"),
        "wall": cfg.get("drum", "wall", fallback="rough"),
        "end_plates": cfg.get("drum", "end_plates", fallback="smooth"),
    }
    if scene["wall"] != "rough" or scene["end_plates"] != "smooth":
        raise InputError(f"{path}: [drum]: the LAMMPS decks model wall = rough and "
                         f"end_plates = smooth only (got wall = {scene['wall']}, "
                         f"end_plates = {scene['end_plates']})")
    species = []
    for section in cfg.sections():
        if section.startswith("species "):
            name = section.split(None, 1)[1]
            species.append({"name": name,
                            "gamma_s": number(cfg, path, section, "gamma_s"),
                            "mu": number(cfg, path, section, "mu")})
    if not species:
        raise InputError(f"{path}: no [species NAME] section")
    k = len(species)
    index = {s["name"]: i for i, s in enumerate(species)}
    # unlike pairs: the lower of the two species' values unless [pair A B] says
    gs = [[min(species[i]["gamma_s"], species[j]["gamma_s"]) for j in range(k)] for i in range(k)]
    mu = [[min(species[i]["mu"], species[j]["mu"]) for j in range(k)] for i in range(k)]
    for section in cfg.sections():
        if section.startswith("pair "):
            names = section.split()[1:]
            if len(names) != 2 or any(n not in index for n in names) or names[0] == names[1]:
                raise InputError(f"{path}: [{section}]: needs two different species of the scene")
            i, j = index[names[0]], index[names[1]]
            for table, key in ((gs, "gamma_s"), (mu, "mu")):
                if cfg.has_option(section, key):
                    table[i][j] = table[j][i] = number(cfg, path, section, key)
    scene["species"] = species
    scene["index"] = index
    scene["gamma_s"] = gs
    scene["mu"] = mu
    return scene


def read_state(path, scene):
    columns = ["species", "d", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"]
    particles = []
    try:
        with open(path, newline="", encoding="utf-8") as f:
            for lineno, row in enumerate(csv.reader(f), start=1):
                if not row or (lineno == 1 and row[0] == "species"):
                    continue
                if len(row) != len(columns):
                    raise InputError(f"{path}:{lineno}: {len(row)} fields, expected "
                                     f"{len(columns)} ({','.join(columns)})")
                name = row[0]
                if name not in scene["index"]:
                    raise InputError(f"{path}:{lineno}: species {name!r} is not in the scene")
                try:
                    values = [float(v) for v in row[1:]]
                except ValueError:
                    raise InputError(f"{path}:{lineno}: a field is not a number") from None
                if not all(math.isfinite(v) for v in values) or values[0] <= 0.0:
                    raise InputError(f"{path}:{lineno}: non-finite value or diameter <= 0")
                particles.append((scene["index"][name], row[1:]))
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror}") from None
    if not particles:
        raise InputError(f"{path}: no particles")
    return particles


def read_export(path, scene):
    """A `tumbler export --lammps` data file: (particles as read_state gives
    them, dt from its "# dt = " header comment). Type k is the scene's k-th
    species; the "# types:" comment must agree."""
    try:
        with open(path, encoding="utf-8") as f:
            lines = f.read().split("\n")
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"{path}: cannot read: {e}") from None
    dt, natoms, section, atoms, vel = None, None, None, {}, {}
    names = [s["name"] for s in scene["species"]]
    for lineno, line in enumerate(lines, start=1):
        if lineno == 1:
            continue
        if line.startswith("# dt = "):
            try:
                dt = float(line.split()[3])
            except (IndexError, ValueError):
                raise InputError(f"{path}:{lineno}: dt comment: not a number") from None
        elif line.startswith("# types:"):
            want = ", ".join(f"{k + 1} = {n}" for k, n in enumerate(names))
            if line.split(":", 1)[1].split(" (")[0].strip() != want:
                raise InputError(f"{path}:{lineno}: types {line[8:].strip()!r} are not the "
                                 f"scene's species in order ({want})")
        body = line.split("#")[0].split()
        if not body:
            continue
        if section is None and body[-1] == "atoms" and len(body) == 2:
            natoms = int(body[0])
        elif body[0] in ("Atoms", "Velocities"):
            section = body[0]
        elif section == "Atoms":
            if len(body) != 7:
                raise InputError(f"{path}:{lineno}: Atoms: {len(body)} fields, expected 7")
            c = int(body[1]) - 1
            if not 0 <= c < len(names):
                raise InputError(f"{path}:{lineno}: type {body[1]}: the scene has {len(names)} species")
            atoms[int(body[0])] = (c, [body[2]] + body[4:7])
        elif section == "Velocities":
            if len(body) != 7:
                raise InputError(f"{path}:{lineno}: Velocities: {len(body)} fields, expected 7")
            vel[int(body[0])] = body[1:7]
    if dt is None or not (math.isfinite(dt) and dt > 0.0):
        raise InputError(f"{path}: no \"# dt = \" header comment with a positive dt: not written by "
                         "tumbler export --lammps? (give CSV and DT instead)")
    if natoms is None or len(atoms) != natoms or set(vel) != set(atoms):
        raise InputError(f"{path}: {len(atoms)} Atoms rows and {len(vel)} Velocities rows, header "
                         f"{natoms} atoms (truncated?)")
    return [(atoms[i][0], atoms[i][1] + vel[i]) for i in sorted(atoms)], dt


def write(path, text):
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


def write_data(out, scene, particles):
    # every particle lies inside the drum; the box (fixed boundaries) leaves a
    # margin so that none is lost to a box face before a wall pushes it back
    R, L, pad = scene["R"], scene["L"], 1.0
    density = repr(6.0 / math.pi)  # m = (pi/6) d^3 * 6/pi = d^3 (MODEL.md)
    lines = [f"tumbler state, {len(particles)} particles (bench/lammps/state2data.py)", "",
             f"{len(particles)} atoms", f"{len(scene['species'])} atom types", "",
             f"{-R - pad!r} {R + pad!r} xlo xhi", f"{-R - pad!r} {R + pad!r} ylo yhi",
             f"{-pad!r} {L + pad!r} zlo zhi", "", "Atoms # sphere", ""]
    for n, (c, f) in enumerate(particles, start=1):
        lines.append(f"{n} {c + 1} {f[0]} {density} {f[1]} {f[2]} {f[3]}")
    lines += ["", "Velocities", ""]
    for n, (c, f) in enumerate(particles, start=1):
        lines.append(f"{n} {f[4]} {f[5]} {f[6]} {f[7]} {f[8]} {f[9]}")
    write(os.path.join(out, "drum.data"), "\n".join(lines) + "\n")


def write_vars(out, scene, particles, dt, ntypes):
    s = scene
    dmax = max(float(f[0]) for c, f in particles)
    text = (f"# drum and time step of the tumbler run (bench/lammps/state2data.py)\n"
            f"variable R equal {s['R']!r}\n"
            f"variable L equal {s['L']!r}\n"
            f"variable omega equal {s['omega']!r}\n"
            f"variable g equal {s['g']!r}\n"
            f"variable dt equal {dt!r}\n"
            f"variable ntypes equal {ntypes}\n"
            f"variable dmax equal {dmax!r}\n")
    write(os.path.join(out, "drum.vars"), text)


def granular_law(kn, gamma_n, kg, gamma_s, mu):
    """pair_style granular coefficients for MODEL.md Eq. 1 and Eq. 2.
    damping velocity: eta_n = eta_n0 = gamma_n (force per velocity, not per
    mass); the tangential damping is x_gamma_t * eta_n, so x = gamma_s/gamma_n."""
    if gamma_n <= 0.0:
        raise InputError("gamma_n = 0: LAMMPS scales the tangential damping by eta_n, "
                         "so gamma_s cannot be expressed")
    x = gamma_s / gamma_n
    return (f"hooke {kn!r} {gamma_n!r} tangential linear_history {kg!r} {x!r} {mu!r} "
            f"damping velocity")


def write_pairs(out, scene, particles):
    s, k = scene, len(scene["species"])
    # the cutoff of a type pair is the sum of the two types' largest radii,
    # what LAMMPS derives itself, but given explicitly: a pair_style granular
    # read back from a restart file of this version has no cutoff otherwise
    rmax = [0.0] * k
    for c, f in particles:
        rmax[c] = max(rmax[c], 0.5 * float(f[0]))
    lines = ["# MODEL.md Eq. 1 and 2 per type pair (bench/lammps/state2data.py)",
             "pair_style granular"]
    for i in range(k):
        for j in range(i, k):
            law = granular_law(s["kn"], s["gamma_n"], s["kg"], s["gamma_s"][i][j], s["mu"][i][j])
            lines.append(f"pair_coeff {i + 1} {j + 1} {law} cutoff {rmax[i] + rmax[j]!r}")
    write(os.path.join(out, "pair-granular.lmp"), "\n".join(lines) + "\n")

    # gran/hooke/history has one global law whose dampings are per unit
    # effective mass: take the most numerous species' own pair at its mean
    # mass, so the cost is that of the same contacts (the physics of the
    # other pairs differs; docs/performance.md)
    counts = [0] * k
    mass = [0.0] * k
    for c, f in particles:
        counts[c] += 1
        mass[c] += float(f[0]) ** 3
    c = max(range(k), key=lambda i: counts[i])
    meff = 0.5 * mass[c] / counts[c]
    lines = ["# one global law: the most numerous species' own pair at its mean mass",
             f"# species {s['species'][c]['name']}, m_eff = {meff:.6g} (bench/lammps/state2data.py)",
             f"pair_style gran/hooke/history {s['kn']!r} {s['kg']!r} {s['gamma_n'] / meff!r} "
             f"{s['gamma_s'][c][c] / meff!r} {s['mu'][c][c]!r} 1",
             "pair_coeff * *"]
    write(os.path.join(out, "pair-hooke.lmp"), "\n".join(lines) + "\n")


def write_model(out, scene):
    s, k = scene, len(scene["species"])
    # the curved wall applies Eq. 1 and Eq. 2 with the particle's own species,
    # so one fix per species group; the drum turns about +z at omega. Its end
    # faces are open: the end plates are separate, smooth planes.
    lines = ["# the drum's walls, gravity and integrator (bench/lammps/state2data.py)",
             "variable theta equal v_omega*time"]
    lines += [f"group t{i + 1} type {i + 1}" for i in range(k)]
    lines.append("region drum cylinder z 0 0 ${R} 0 ${L} side in open 1 open 2 units box "
                 "rotate v_theta 0 0 0 0 0 1")
    for i in range(k):
        law = granular_law(s["kn"], s["gamma_n"], s["kg"], s["gamma_s"][i][i], s["mu"][i][i])
        lines.append(f"fix wall{i + 1} t{i + 1} wall/gran/region granular {law} region drum")
    # smooth end plates: Eq. 1 only, a frictionless tangential law
    lines.append(f"fix ends all wall/gran granular hooke {s['kn']!r} {s['gamma_n']!r} "
                 "tangential linear_nohistory 0.0 0.0 damping velocity zplane 0.0 ${L}")
    lines.append("fix grav all gravity ${g} vector 0 -1 0")
    lines.append("fix integrate all nve/sphere")
    write(os.path.join(out, "model.lmp"), "\n".join(lines) + "\n")


def main(argv):
    if len(argv) not in (4, 5):
        sys.stderr.write(__doc__)
        return 1
    scene_path, out = argv[1], argv[-1]
    try:
        scene = read_scene(scene_path)
        if len(argv) == 4:
            particles, dt = read_export(argv[2], scene)
        else:
            dt_text = argv[3]
            try:
                dt = float(dt_text)
            except ValueError:
                dt = float("nan")
            if not (math.isfinite(dt) and dt > 0.0):
                raise InputError(f"DT: not a positive number: {dt_text!r}")
            particles = read_state(argv[2], scene)
        os.makedirs(out, exist_ok=True)
        write_data(out, scene, particles)
        write_vars(out, scene, particles, dt, len(scene["species"]))
        write_pairs(out, scene, particles)
        write_model(out, scene)
    except InputError as e:
        sys.stderr.write(f"state2data: {e}\n")
        return 2
    except OSError as e:
        sys.stderr.write(f"state2data: {out}: {e.strerror}\n")
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
