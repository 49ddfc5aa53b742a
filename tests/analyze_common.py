"""Helpers shared by the analysis tests (test_analyze_render, _bands,
_surface, _report, _run_bands; not a test itself: no test_ prefix). Binary location, running it with the
crash and sanitizer checks, a PNG decoder (zlib and the PNG row filters, no
extra package), CSV reading, and h5py writers of synthetic frame files."""
import math
import os
import struct
import subprocess
import sys
import zlib


def fail(msg):
    print("%s: FAIL: %s" % (os.path.basename(sys.argv[0]), msg), file=sys.stderr)
    sys.exit(1)


try:
    import numpy as np
    import h5py
except ImportError as e:
    fail("%s for %s (Debian: apt install python3-numpy python3-h5py)" % (e, sys.executable))

TUMBLER = os.environ.get("TUMBLER") or fail("TUMBLER not set (run through ctest)")
WORK = os.environ.get("WORK") or fail("WORK not set (run through ctest)")
ANALYZE = os.environ.get("ANALYZE") or os.path.join(os.path.dirname(TUMBLER), "analysis", "tumbler-analyze")
if not os.access(ANALYZE, os.X_OK):
    fail("no analysis binary at %s" % ANALYZE)
os.makedirs(WORK, exist_ok=True)
checks = 0


def check(cond, msg):
    global checks
    checks += 1
    if not cond:
        fail(msg)


def analyze(*args, status=0):
    r = subprocess.run([ANALYZE] + [str(a) for a in args], stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True)
    check(r.returncode >= 0, "tumbler-analyze %s crashed (signal %d)\nstderr:\n%s"
          % (" ".join(map(str, args)), -r.returncode, r.stderr))
    check("AddressSanitizer" not in r.stderr and "runtime error" not in r.stderr,
          "sanitizer report from %s:\n%s" % (" ".join(map(str, args)), r.stderr))
    if status is not None:
        check(r.returncode == status, "tumbler-analyze %s exited %d, expected %d\nstdout:\n%s\nstderr:\n%s"
              % (" ".join(map(str, args)), r.returncode, status, r.stdout, r.stderr))
    return r


def read_png(path):
    """RGB(A) 8-bit non-interlaced PNG -> list of rows of (r, g, b)."""
    data = open(path, "rb").read()
    check(data[:8] == b"\x89PNG\r\n\x1a\n", "%s is not a PNG" % path)
    pos, idat, hdr = 8, b"", None
    while pos < len(data):
        n, typ = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if typ == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif typ == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, ctype, _, _, interlace = hdr
    check(depth == 8 and ctype in (2, 6) and interlace == 0, "unexpected PNG format %s" % (hdr,))
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev, i = [], bytearray(stride), 0
    for _ in range(h):
        f = raw[i]
        line = bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[x] = (line[x] + pr) & 255
        rows.append([tuple(line[k * bpp:k * bpp + 3]) for k in range(w)])
        prev = line
    return w, h, rows


def read_csv(path):
    head, rows, comments = None, [], []
    for line in open(path):
        line = line.rstrip("\n")
        if line.startswith("#"):
            comments.append(line)
        elif head is None:
            head = line.split(",")
        else:
            rows.append(line.split(","))
    return comments, head, rows


def names_attr(obj, names):
    obj.attrs["species_names"] = np.array([n.encode() for n in names], dtype="S8")


NAMES = ["b", "m", "s"]


def write_frames(path, frames, species, diam, radius, length, with_diameter=True, shape3=True):
    with h5py.File(path, "w") as f:
        f.attrs["dt"] = 0.01
        f.attrs["omega"] = 2 * math.pi
        f.create_group("h5md").attrs["version"] = np.array([1, 0], dtype=np.int32)
        a = f.create_group("particles/all")
        a["box/edges"] = np.array([2 * radius, 2 * radius, length])
        a["species"] = np.asarray(species, dtype=np.int32)
        names_attr(a["species"], NAMES)
        if with_diameter:
            a["diameter"] = np.asarray(diam, dtype=np.float64)
        v = np.asarray(frames, dtype=np.float32)
        a["position/value"] = v if shape3 else v[:, :, :2]
        a["position/step"] = np.arange(1, len(frames) + 1, dtype=np.int64) * 100
        a["position/time"] = np.arange(1, len(frames) + 1, dtype=np.float64)


# Okabe & Ito's colour-blind-safe palette (jfly.uni-koeln.de/color, 2002),
# written out here from the source, not from analysis/palette.h: b
# vermillion, m bluish green, s blue; the species colours of every plot and
# of the renders' default.
PALETTE = {"b": (213, 94, 0), "m": (0, 158, 115), "s": (0, 114, 178)}


def write_profiles(path, vol, width, length, missing=()):
    """A run.h5-like file: axial volumes (T, K, S), one sample per revolution."""
    T = vol.shape[0]
    with h5py.File(path, "w") as f:
        f.attrs["dt"] = 0.01
        f.attrs["omega"] = 2 * math.pi        # one revolution per time unit
        f.create_group("h5md").attrs["version"] = np.array([1, 0], dtype=np.int32)
        f.create_dataset("particles/all/box/edges", data=np.array([10.0, 10.0, length]))
        g = f.create_group("observables/axial_volume")
        g.attrs["slice_width"] = width
        g.attrs["nslices"] = vol.shape[2]
        names_attr(g, NAMES)
        v = vol.copy()
        for t in missing:
            v[t] = np.nan
        g["value"] = v
        g["step"] = np.arange(1, T + 1, dtype=np.int64) * 100
        g["time"] = np.arange(1, T + 1, dtype=np.float64)


def png_size(path):
    """(width, height) of a PNG whose chunks' CRCs hold and whose image data
    inflates to exactly its rows: a whole, undamaged file (no pixel decoding)."""
    data = open(path, "rb").read()
    check(data[:8] == b"\x89PNG\r\n\x1a\n", "%s is not a PNG" % path)
    pos, idat, hdr = 8, b"", None
    while pos + 12 <= len(data):
        n, typ = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        crc = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])[0] if pos + 12 + n <= len(data) else None
        check(crc == zlib.crc32(typ + body), "%s: chunk %s damaged" % (path, typ))
        if typ == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif typ == b"IDAT":
            idat += body
        pos += 12 + n
    check(hdr is not None and hdr[2] == 8 and hdr[3] in (2, 6), "%s: unexpected header %s" % (path, hdr))
    w, h = hdr[0], hdr[1]
    raw = zlib.decompress(idat)
    check(len(raw) == h * (1 + w * (3 if hdr[3] == 2 else 4)), "%s: image data of the wrong length" % path)
    return w, h
