"""The zstd filter as the plugin h5py and tumbler-analyze load
(build/hdf5-plugins/libh5zstd_tumbler.so, engine/io/h5zstd.c), on a file whose
profile chunks are replaced by hand-made zstd frames (H5Dwrite_chunk through
h5py's write_direct_chunk; the frames use raw blocks, so no zstd module is
needed): a frame of the chunk's size reads back; a frame shorter or longer
than the chunk, or truncated, is a read error in h5py and makes
`tumbler-analyze spacetime` exit 2 naming the dataset, where HDF5 used to
copy a whole chunk out of the short buffer (heap bytes plotted, exit 0).
Also: a dataset h5py creates through the plugin records the chunk's byte
size in its cd_values (docs/output.md).

Environment (set by ctest): TUMBLER, SRC, WORK, HDF5_PLUGIN_PATH.
"""
import os
import struct
import sys

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from analyze_common import WORK, analyze, check, write_profiles  # noqa: E402

MARKER = 0x54425a31  # "TBZ1"


def frame(content, claimed=None):
    """One zstd frame: magic, header (single segment, 8-byte content size),
    one last raw block holding content."""
    size = len(content) if claimed is None else claimed
    head = struct.pack("<IBQ", 0xFD2FB528, 0xE0, size)
    block = struct.pack("<I", 1 | (len(content) << 3))[:3]
    return head + block + content


def profile_file(name):
    T, K, S = 4, 3, 5
    path = os.path.join(WORK, name)
    vol = np.arange(T * K * S, dtype=np.float64).reshape(T, K, S) * 0.01 + 0.5
    write_profiles(path, vol, 2.0, 10.0)
    with h5py.File(path, "r+") as f:
        g = f["observables/axial_volume"]
        del g["value"]
        g.create_dataset("value", data=vol, chunks=(1, K, S), compression=32015, compression_opts=(3,))
    return path, vol


def test_cd_values():
    path, vol = profile_file("cd.h5")
    with h5py.File(path, "r") as f:
        fid, flags, cd, name = f["observables/axial_volume/value"].id.get_create_plist().get_filter(0)
        check(fid == 32015 and tuple(cd) == (3, MARKER, 3 * 5 * 8),
              "cd_values of a dataset made through the plugin: %s" % (cd,))
        check(np.array_equal(f["observables/axial_volume/value"][...], vol), "plugin round trip")


def test_crafted_chunks():
    chunk = 3 * 5 * 8
    for what, data, good in [
            ("exact", lambda c: frame(c), True),
            ("short", lambda c: frame(c[:chunk // 2]), False),
            ("long", lambda c: frame(c + b"\0" * 16), False),
            ("claims more than it holds", lambda c: frame(c[:chunk - 8], claimed=chunk), False),
            ("truncated", lambda c: frame(c)[:-9], False),
            ("garbage", lambda c: bytes(range(256))[:chunk], False)]:
        path, vol = profile_file("chunk-%s.h5" % what.split()[0])
        want = vol[2] * 3.0
        with h5py.File(path, "r+") as f:
            d = f["observables/axial_volume/value"]
            d.id.write_direct_chunk((2, 0, 0), data(want.astype("<f8").tobytes()), filter_mask=0)
        with h5py.File(path, "r") as f:
            d = f["observables/axial_volume/value"]
            try:
                got, err = d[2], None
            except OSError as e:
                got, err = None, e
        if good:
            check(err is None and np.array_equal(got, want), "%s frame: read %s, error %s" % (what, got, err))
            analyze("spacetime", path, "-o", os.path.join(WORK, "st"))
        else:
            check(err is not None, "%s frame read without an error: %s" % (what, got))
            r = analyze("spacetime", path, "-o", os.path.join(WORK, "st"), status=2)
            check(path in r.stderr and "observables/axial_volume/value" in r.stderr and "sample 2" in r.stderr,
                  "%s frame: message %s" % (what, r.stderr))


if __name__ == "__main__":
    os.makedirs(WORK, exist_ok=True)
    test_cd_values()
    test_crafted_chunks()
    import analyze_common
    print("test_h5zstd_read: %d checks, 0 failed" % analyze_common.checks)
