#!/usr/bin/env python3
"""Times render, bands and merge on a run-B-sized output file.

    HDF5_PLUGIN_PATH=build/hdf5-plugins python3 bench/analyze_scale.py build/analysis/tumbler-analyze [DIR]

Writes DIR/runB-like.h5 (default /tmp/analyze-scale): 45 000 particles of
run B's sizes in a drum of L = 360, D = 30; 3000 axial profiles (360
slices of width 1) and 30 frames, one chunk per sample, zstd-compressed as
the engine writes them. The bands follow run B's end state (19 bands,
b | m | s | m | b ...), and one s band shrinks from revolution 1000 and is
gone at 1500, so its two m neighbours merge there. Prints the wall time
of each product (the figures in README.md, "Analysis")."""
import math
import os
import subprocess
import sys
import time

import h5py
import numpy as np

ANALYZE = sys.argv[1] if len(sys.argv) > 1 else "build/analysis/tumbler-analyze"
DIR = sys.argv[2] if len(sys.argv) > 2 else "/tmp/analyze-scale"
os.makedirs(DIR, exist_ok=True)
PATH = os.path.join(DIR, "runB-like.h5")
L, D, S, T, F = 360.0, 30.0, 360, 3000, 30
N = {"b": 3338, "m": 13077, "s": 28585}
DIAM = {"b": 2.244924097, "m": 1.459200663, "s": 1.122462048}
ORDER = ["b", "m", "s", "m"]


def layout(rev):
    """Band edges at revolution rev: 20 bands of 18 d; band 10 (an s band between two m bands)
    shrinks between revolutions 1000 and 1500 and then is gone."""
    edges, species = [], []
    shrink = min(1.0, max(0.0, (rev - 1000) / 500))
    for i in range(20):
        lo, hi = i * 18.0, (i + 1) * 18.0
        if i == 10:
            mid, half = 0.5 * (lo + hi), 9.0 * (1 - shrink)
            edges += [(lo, mid - half), (mid - half, mid + half), (mid + half, hi)]
            species += ["m", "s", "m"] if half > 0 else ["m", "m", "m"]
            continue
        edges.append((lo, hi))
        species.append(ORDER[i % 4])
    return edges, species


def profile(rev):
    v = np.full((3, S), 0.3)
    edges, species = layout(rev)
    for (lo, hi), c in zip(edges, species):
        k0, k1 = int(round(lo)), int(round(hi))
        v["bms".index(c), k0:k1] = 3.0
    return v


def positions(rev, rng, sp):
    """Each particle inside a band of its species (the nearest one), at a
    random place in the lower half of the drum."""
    edges, species = layout(rev)
    pos = np.zeros((len(sp), 3), dtype=np.float32)
    for c in "bms":
        idx = np.where(sp == "bms".index(c))[0]
        bands = [e for e, s_ in zip(edges, species) if s_ == c and e[1] > e[0]]
        pick = rng.integers(0, len(bands), size=len(idx))
        lo = np.array([bands[k][0] for k in pick])
        hi = np.array([bands[k][1] for k in pick])
        z = lo + rng.uniform(0, 1, size=len(idx)) * (hi - lo)
        rad = rng.uniform(0, D / 2 - DIAM[c], size=len(idx))
        ang = rng.uniform(math.pi, 2 * math.pi, size=len(idx))
        pos[idx, 0] = rad * np.cos(ang)
        pos[idx, 1] = rad * np.sin(ang)
        pos[idx, 2] = z
    return pos


def build():
    rng = np.random.default_rng(7)
    sp = np.concatenate([np.full(N[c], "bms".index(c), dtype=np.int32) for c in "bms"])
    diam = np.array([DIAM["bms"[k]] for k in sp])
    zstd = {"compression": 32015, "shuffle": True}    # tumbler's zstd plugin (HDF5_PLUGIN_PATH)
    with h5py.File(PATH, "w") as f:
        f.attrs["dt"] = 0.00209133
        f.attrs["omega"] = 0.2
        f.create_group("h5md").attrs["version"] = np.array([1, 0], dtype=np.int32)
        a = f.create_group("particles/all")
        a["box/edges"] = np.array([D, D, L])
        a["species"] = sp
        a["species"].attrs["species_names"] = np.array([b"b", b"m", b"s"], dtype="S2")
        a["diameter"] = diam
        period = 2 * math.pi / 0.2
        frame_revs = np.arange(1, F + 1) * (T // F)
        fv = a.create_dataset("position/value", (F, len(sp), 3), dtype=np.float32,
                              chunks=(1, len(sp), 3), **zstd)
        for i, rv in enumerate(frame_revs):
            fv[i] = positions(rv, rng, sp)
        a["position/step"] = (frame_revs * period / 0.00209133).astype(np.int64)
        a["position/time"] = frame_revs * period
        g = f.create_group("observables/axial_volume")
        g.attrs["slice_width"] = 1.0
        g.attrs["nslices"] = S
        g.attrs["species_names"] = np.array([b"b", b"m", b"s"], dtype="S2")
        pv = g.create_dataset("value", (T, 3, S), dtype=np.float64, chunks=(1, 3, S), **zstd)
        for t in range(T):
            pv[t] = profile(t + 1)
        revs = np.arange(1, T + 1)
        g["step"] = (revs * period / 0.00209133).astype(np.int64)
        g["time"] = revs * period


def timed(*args):
    t0 = time.time()
    r = subprocess.run([ANALYZE] + [str(a) for a in args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    dt = time.time() - t0
    if r.returncode:
        sys.exit("%s failed (%d): %s" % (" ".join(map(str, args)), r.returncode, r.stderr))
    print("%-8s %6.2f s   %s" % (args[0], dt, r.stdout.splitlines()[0]))
    return r


if __name__ == "__main__":
    if not os.path.exists(PATH):
        build()
    out = os.path.join(DIR, "out")
    timed("render", PATH, "--at", 3000, "--view", "top", "-o", out + "-top")
    timed("render", PATH, "--at", 3000, "--view", "slices:90,180,270", "-o", out + "-slices")
    timed("bands", PATH, "-o", out + "-bands")
    timed("merge", PATH, "--event", 1, "-o", out + "-merge")
