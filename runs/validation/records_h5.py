#!/usr/bin/env python3
"""A run's recorded output without its frames, in one small file.

    /usr/bin/python3 runs/validation/records_h5.py RUNDIR OUT.h5 [EARLIER.h5]

Copies RUNDIR/output/run.h5 (the index over the segment files,
docs/output.md) into OUT.h5 as ordinary gzip-compressed datasets: the root
and h5md attributes, every observable (the axial profiles and the energy,
contact and overlap series) and the box, but not the frames
(particles/all/position) nor the per-particle arrays. EARLIER.h5, a file
this script wrote before (the records a run had when it was packed and
moved to this machine), goes first: its samples before run.h5's first one
are prepended, series by series, so the records stay whole across moves. What is committed of
a validation run (runs/validation/run.sh save) is this and the newest
checkpoint: the profiles stay analysable (`tumbler-analyze spacetime`,
`profiles`, `bands`, `surface` read OUT.h5 as they read run.h5) and the
frames, which the checkpoint and the scene reproduce bit for bit by running
again, are not committed in bulk. Needs h5py (python3-h5py) and tumbler's
zstd filter plugin for the segments: HDF5_PLUGIN_PATH, by default this
tree's build/hdf5-plugins.
"""
import os
import sys

if "HDF5_PLUGIN_PATH" not in os.environ:   # read by HDF5 at its first filter lookup
    os.environ["HDF5_PLUGIN_PATH"] = os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "..", "..", "build", "hdf5-plugins")
import h5py  # noqa: E402
import numpy as np  # noqa: E402

SKIP_ROOT_ATTRS = {"nsegments", "segments_hash"}   # they describe the index, not the records


def copy_attrs(src, dst, skip=()):
    for k, v in src.attrs.items():
        if k not in skip:
            dst.attrs[k] = v


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__.strip().splitlines()[2].strip())
    rundir, out = sys.argv[1:3]
    earlier = h5py.File(sys.argv[3], "r") if len(sys.argv) == 4 else None
    index = os.path.join(rundir, "output", "run.h5")
    if not os.path.exists(index):
        sys.exit(f"records_h5.py: {index}: no such file (has the run advanced?)")
    with h5py.File(index, "r") as f, h5py.File(out + ".tmp", "w") as g:
        copy_attrs(f, g, SKIP_ROOT_ATTRS)
        for name in ("h5md", "h5md/author", "h5md/creator", "observables"):
            if name in f:
                copy_attrs(f[name], g.require_group(name))
        for name, obs in f.get("observables", {}).items():
            grp = g.create_group("observables/" + name)
            copy_attrs(obs, grp)
            series = {part: obs[part][...] for part in ("value", "step", "time")}
            if np.isnan(series["value"]).any():
                print(f"records_h5.py: warning: {index}: observables/{name} has missing samples "
                      f"(NaN: their segment files are gone)", file=sys.stderr)
            if earlier is not None and "observables/" + name in earlier:
                old = earlier["observables/" + name]
                first = series["step"][0] if len(series["step"]) else np.iinfo(np.int64).max
                keep = old["step"][...] < first
                series = {part: np.concatenate([old[part][...][keep], data]) for part, data in series.items()}
            for part, data in series.items():
                grp.create_dataset(part, data=data, compression="gzip", compression_opts=9, shuffle=True)
        if "particles/all/box" in f:
            box = g.create_group("particles/all/box")
            copy_attrs(f["particles/all/box"], box)
            box["edges"] = f["particles/all/box/edges"][...]
    if earlier is not None:
        earlier.close()
    os.replace(out + ".tmp", out)
    print(f"records_h5.py: wrote {out} ({os.path.getsize(out) / 1e6:.2f} MB)")


if __name__ == "__main__":
    main()
