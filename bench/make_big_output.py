"""A synthetic run folder of run-B size for timing the analysis products:
    /usr/bin/python3 bench/make_big_output.py OUTDIR [--profiles 4000] [--frames 40] [--particles 45000]

OUTDIR/scene.ini is runs/B.scene; OUTDIR/output/run.h5 has the layout the
engine writes (docs/output.md: H5MD 1.0, one sample per chunk, Fletcher32,
shuffle, zstd 32015 level 3) but as plain datasets, not virtual ones:
- observables/axial_volume: one profile per revolution (T x 3 x 360), b-rich
  bands, two of which drift together and merge at a quarter to a half of
  the run, as in run B;
- particles/all/position: frames spread evenly over the run, the bed a
  sector of the drum under a free surface at 35 degrees, species placed
  along z by the same band pattern at the frame's time;
- observables/kinetic_energy: one value per revolution (what the report
  reads for "revolutions reached").
Not physics: only the sizes, layout and structure of a real run's output.
It is deterministic (seeded) and is not committed (bench/out/ or elsewhere).
Writing zstd needs tumbler's filter plugin: HDF5_PLUGIN_PATH=build/hdf5-plugins
(the default here if it is unset; bench/analysis_times.sh sets it).
"""
import argparse
import math
import os
import shutil
import sys

TOP = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
os.environ.setdefault("HDF5_PLUGIN_PATH", os.path.join(TOP, "build", "hdf5-plugins"))

import numpy as np  # noqa: E402  (after the plugin path: HDF5 reads it once)
import h5py  # noqa: E402
import hdf5plugin  # noqa: E402

L, D, SLICE = 360.0, 30.0, 1.0
NAMES = ["b", "m", "s"]
DIAM = [2.244924097, 1.459200663, 1.122462048]
SHARE = [3338 / 47008, 13077 / 47008, 30593 / 47008]   # run B's proportions
OMEGA, DT = 0.2, 0.00209
THETA = math.radians(35.0)


def b_weight(z, rev, revs):
    """b-rich bands 12 d wide every 30 d; the two at z = 165 and 195 drift
    together from 25% to 50% of the run and merge at z = 180 (the m and s
    between them vanish), as bands do in run B."""
    s = min(max((rev / max(revs, 1) - 0.25) / 0.25, 0.0), 1.0)
    centres = [15.0 + 30.0 * i for i in range(12) if i not in (5, 6)] + [165.0 + 15.0 * s, 195.0 - 15.0 * s]
    w = np.zeros_like(z)
    for c in centres:
        w = np.maximum(w, 1.0 / (1.0 + np.exp(2.0 * (np.abs(z - c) - 6.0))))
    return w


def fractions(z, rev, revs):
    w = b_weight(z, rev, revs)
    b = 0.05 + 0.65 * w
    m = 0.35 - 0.15 * w
    return np.stack([b, m, 1.0 - b - m])          # (3, len(z)), sum 1


def filters():
    return dict(fletcher32=True, shuffle=True, **hdf5plugin.Zstd(clevel=3))


def bed_cross_section(rng, n, r_in):
    """n points in the part of the disc of radius r_in under a line at THETA
    through a point chosen so that the bed fills 40% of the disc."""
    xs, ys = [], []
    c = -0.25 * r_in
    while sum(len(x) for x in xs) < n:
        x = rng.uniform(-r_in, r_in, 4 * n)
        y = rng.uniform(-r_in, r_in, 4 * n)
        keep = (x * x + y * y < r_in * r_in) & (y < math.tan(THETA) * x + c)
        xs.append(x[keep])
        ys.append(y[keep])
    return np.concatenate(xs)[:n], np.concatenate(ys)[:n]


def z_by_species(rng, counts, rev, revs):
    """z of each particle, species by species, drawn from the band pattern."""
    grid = np.linspace(0, L, 3601)
    phi = fractions(grid, rev, revs)
    out = []
    for c, n in enumerate(counts):
        cdf = np.cumsum(phi[c])
        cdf /= cdf[-1]
        out.append(np.interp(rng.uniform(0, 1, n), cdf, grid))
    return np.concatenate(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("outdir")
    ap.add_argument("--profiles", type=int, default=4000)
    ap.add_argument("--frames", type=int, default=40)
    ap.add_argument("--particles", type=int, default=45000)
    a = ap.parse_args()
    src = os.path.join(TOP, "runs", "B.scene")
    os.makedirs(os.path.join(a.outdir, "output"), exist_ok=True)
    shutil.copyfile(src, os.path.join(a.outdir, "scene.ini"))

    rng = np.random.default_rng(2007)
    N, T, F = a.particles, a.profiles, a.frames
    counts = [int(round(N * s)) for s in SHARE[:2]]
    counts.append(N - sum(counts))
    species = np.repeat(np.arange(3, dtype=np.int32), counts)
    diam = np.concatenate([DIAM[c] * (1 + 0.1 * rng.uniform(-1, 1, counts[c])) for c in range(3)])
    vol_total = float(np.sum(math.pi / 6 * diam ** 3))
    steps_per_rev = 2 * math.pi / OMEGA / DT
    S = int(math.ceil(L / SLICE))
    zmid = (np.arange(S) + 0.5) * SLICE

    path = os.path.join(a.outdir, "output", "run.h5")
    with h5py.File(path + ".tmp", "w", libver=("v110", "v110")) as f:
        f.attrs["tumbler_output_format"] = 1
        f.attrs["dt"] = DT
        f.attrs["omega"] = OMEGA
        f.attrs["units"] = "MD"
        f.create_group("h5md").attrs["version"] = np.array([1, 0], dtype=np.int32)
        p = f.create_group("particles/all")
        p["box/edges"] = np.array([D, D, L])
        p["species"] = species
        p["species"].attrs["species_names"] = np.array([n.encode() for n in NAMES], dtype="S1")
        p["diameter"] = diam
        p["id"] = np.arange(N, dtype=np.int32)

        revs = np.arange(1, T + 1)
        steps = np.ceil(revs * steps_per_rev).astype(np.int64)
        g = f.create_group("observables/axial_volume")
        g.attrs["slice_width"] = SLICE
        g.attrs["nslices"] = S
        g.attrs["species_names"] = np.array([n.encode() for n in NAMES], dtype="S1")
        g["step"] = steps
        g["time"] = steps * DT
        v = g.create_dataset("value", (T, 3, S), dtype="f8", chunks=(1, 3, S), **filters())
        per_slice = vol_total / S
        for t0 in range(0, T, 200):             # blocks of samples: bounded memory
            t1 = min(T, t0 + 200)
            block = np.stack([fractions(zmid, r, T) * per_slice for r in revs[t0:t1]])
            v[t0:t1] = block
        e = f.create_group("observables/kinetic_energy")
        e["step"] = steps
        e["time"] = steps * DT
        e["value"] = 1e3 * (1 + 0.01 * rng.standard_normal(T))

        frev = np.linspace(T / F, T, F).round().astype(np.int64)
        fsteps = np.ceil(frev * steps_per_rev).astype(np.int64)
        pos = p.create_group("position")
        pos["step"] = fsteps
        pos["time"] = fsteps * DT
        pv = pos.create_dataset("value", (F, N, 3), dtype="f4", chunks=(1, N, 3), **filters())
        for i, r in enumerate(frev):
            x, y = bed_cross_section(rng, N, 0.5 * D - 1.2)
            z = z_by_species(rng, counts, r, T)
            pv[i] = np.stack([x, y, z], axis=1).astype(np.float32)
            print("frame %d/%d (revolution %d)" % (i + 1, F, r), end="\r", file=sys.stderr)
    os.replace(path + ".tmp", path)
    print("wrote %s: %d particles, %d profiles x %d slices, %d frames (%.0f MB)"
          % (path, N, T, S, F, os.path.getsize(path) / 1e6))


if __name__ == "__main__":
    main()
