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


def series_of(group, where):
    """(value, step, time) of one observable, its missing samples (a gone
    segment reads NaN time through the index) left out with a warning."""
    data = {part: group[part][...] for part in ("value", "step", "time")}
    gone = np.isnan(data["time"])
    if gone.any():
        print(f"records_h5.py: warning: {where}: {int(gone.sum())} samples of {group.name} are missing "
              f"(their segment files are gone): left out", file=sys.stderr)
        data = {part: d[~gone] for part, d in data.items()}
    return data


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__.strip().splitlines()[2].strip())
    rundir, out = sys.argv[1:3]
    index = os.path.join(rundir, "output", "run.h5")
    if not os.path.exists(index):
        sys.exit(f"records_h5.py: {index}: no such file (has the run advanced?)")
    earlier = h5py.File(sys.argv[3], "r") if len(sys.argv) == 4 else None
    with h5py.File(index, "r") as f, h5py.File(out + ".tmp", "w") as g:
        # the header from the index, else (an index without records yet) from the earlier file
        for src in (earlier, f):
            if src is None:
                continue
            copy_attrs(src, g, SKIP_ROOT_ATTRS)
            for name in ("h5md", "h5md/author", "h5md/creator", "observables", "particles/all/box"):
                if name in src:
                    copy_attrs(src[name], g.require_group(name))
            if "particles/all/box/edges" in src:
                if "particles/all/box/edges" in g:
                    del g["particles/all/box/edges"]
                g["particles/all/box/edges"] = src["particles/all/box/edges"][...]
        names = set(f.get("observables", {}))
        if earlier is not None:
            names |= set(earlier.get("observables", {}))
        for name in sorted(names):
            key = "observables/" + name
            new = series_of(f[key], index) if key in f else None
            old = series_of(earlier[key], sys.argv[3]) if earlier is not None and key in earlier else None
            if new is not None and old is not None:
                first = new["step"].min() if len(new["step"]) else np.iinfo(np.int64).max
                keep = old["step"] < first     # the samples recorded before the move
                data = {part: np.concatenate([old[part][keep], new[part]]) for part in new}
            else:
                data = new if new is not None else old
            grp = g.require_group(key)
            copy_attrs((f if key in f else earlier)[key], grp)
            for part, d in data.items():
                grp.create_dataset(part, data=d, compression="gzip", compression_opts=9, shuffle=True)
    if earlier is not None:
        earlier.close()
    os.replace(out + ".tmp", out)
    print(f"records_h5.py: wrote {out} ({os.path.getsize(out) / 1e6:.2f} MB)")


if __name__ == "__main__":
    main()
