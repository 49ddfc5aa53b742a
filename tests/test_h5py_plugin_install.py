"""Other readers find tumbler's zstd filter (32015) where the plugin is put
(issue 16, "Readable by default"). On a real segment (demo scene, 3000
steps, one frame at step 3000):
- with HDF5_PLUGIN_PATH at an empty folder, h5py and h5dump fail to read
  the frame (the control: Debian ships no filter 32015), but h5dump shows
  the root attribute `compression`, which names the filter and the fix;
- with the plugin copied into a temporary folder named by HDF5_PLUGIN_PATH,
  h5py and h5dump (-b LE, raw bytes) read the frame, equal to the float32 of
  the positions `tumbler export --csv` prints from the checkpoint of that
  step (the engine's compiled-in filter, an independent reader);
- `cmake --install BUILD --component hdf5-plugin` into a DESTDIR puts
  exactly the plugin into the folder libhdf5 itself reports as its default
  plugin path (h5py.h5pl with HDF5_PLUGIN_PATH unset), and into the
  plugin folder of each MPI build of libhdf5 beside it (Debian's
  hdf5/openmpi, which ParaView links), and that installed copy decodes too. heavy_h5py_default_plugin.sh installs for real.

Environment (set by ctest): TUMBLER (build/tumbler: its folder is the
build), SRC, WORK, HDF5_PLUGIN_PATH (build/hdf5-plugins).
"""
import csv
import os
import shutil
import subprocess
import sys

import numpy as np

PYTHON = "/usr/bin/python3"  # Debian's, which has h5py
FRAME = "/particles/all/position/value"
PLUGIN = "libh5zstd_tumbler.so"

READER = r"""
import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r") as f:
    steps = f["particles/all/position/step"][...]
    value = f["%s"][...]
np.save(sys.argv[2], value)
print(",".join(str(int(s)) for s in steps))
""" % FRAME


def fail(msg):
    print("test_h5py_plugin_install: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


def run(args, env=None, ok=True):
    r = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    if ok and r.returncode != 0:
        fail("%s exited with %d\nstdout:\n%s\nstderr:\n%s"
             % (" ".join(args), r.returncode, r.stdout, r.stderr))
    return r


def env_with(plugin_path):
    e = dict(os.environ)
    e.pop("HDF5_PLUGIN_PATH", None)
    if plugin_path is not None:
        e["HDF5_PLUGIN_PATH"] = plugin_path
    return e


def h5py_read(seg, plugin_path, out):
    r = run([PYTHON, "-c", READER, seg, out], env=env_with(plugin_path), ok=False)
    return r, (np.load(out) if r.returncode == 0 else None)


def h5dump_read(seg, plugin_path, out):
    if os.path.exists(out):
        os.remove(out)
    r = run(["h5dump", "-b", "LE", "-o", out, "-d", FRAME, seg], env=env_with(plugin_path), ok=False)
    data = open(out, "rb").read() if os.path.exists(out) else b""
    return r, data


def main():
    tumbler, src, work = os.environ["TUMBLER"], os.environ["SRC"], os.environ["WORK"]
    build = os.path.dirname(os.path.abspath(tumbler))
    built_plugin = os.path.join(os.environ["HDF5_PLUGIN_PATH"], PLUGIN)
    if shutil.which("h5dump") is None:
        fail("h5dump is missing (Debian: apt install hdf5-tools; scripts/install-deps)")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    rundir = os.path.join(work, "run")
    run([tumbler, "init", os.path.join(src, "runs", "demo.scene"), rundir])
    run([tumbler, "advance", rundir, "--steps", "3000"])
    csv_path = os.path.join(work, "p.csv")
    run([tumbler, "export", rundir, "--csv", csv_path])
    with open(csv_path, newline="") as f:
        rows = [r for r in list(csv.reader(f))[1:] if r]
    want = np.array([[float(v) for v in r[2:5]] for r in rows]).astype(np.float32)
    seg = os.path.join(rundir, "output", "seg-000000000001-000000003000.h5")
    if not os.path.exists(seg):
        fail("no segment %s after 3000 steps" % seg)
    npy = os.path.join(work, "frame.npy")
    raw = os.path.join(work, "frame.bin")

    # control: no filter 32015 anywhere -> both readers fail
    empty = os.path.join(work, "empty")
    os.makedirs(empty)
    r, got = h5py_read(seg, empty, npy)
    if got is not None:
        fail("h5py read the frame with no plugin in HDF5_PLUGIN_PATH=%s" % empty)
    r, data = h5dump_read(seg, empty, raw)
    if data:
        fail("h5dump wrote %d bytes of the frame with no plugin" % len(data))
    # ... and what they can read, the file's attributes, names the filter and the fix
    r = run(["h5dump", "-A", "-a", "/compression", seg], env=env_with(empty), ok=False)
    for needed in ("32015", "--component hdf5-plugin", "HDF5_PLUGIN_PATH"):
        if needed not in r.stdout:
            fail("with no plugin, h5dump -A shows no %r in the file's compression note:\n%s%s"
                 % (needed, r.stdout, r.stderr))

    def check_folder(folder, what):
        r, got = h5py_read(seg, folder, npy)
        if got is None:
            fail("h5py cannot read the frame with %s (HDF5_PLUGIN_PATH=%s):\n%s"
                 % (what, folder, r.stderr))
        if r.stdout.strip() != "3000":
            fail("frame steps %r, expected 3000" % r.stdout.strip())
        if got.shape != (1,) + want.shape or not np.array_equal(got[0], want):
            fail("h5py's frame (%s) differs from the exported checkpoint" % what)
        r, data = h5dump_read(seg, folder, raw)
        if data != want.astype("<f4").tobytes():
            fail("h5dump's frame (%s, %d bytes) differs from the exported checkpoint:\n%s%s"
                 % (what, len(data), r.stdout, r.stderr))

    copied = os.path.join(work, "plugins")
    os.makedirs(copied)
    shutil.copy(built_plugin, copied)
    check_folder(copied, "the plugin copied into a folder")

    # the install step: into the folder HDF5 itself searches by default
    r = run([PYTHON, "-c", "import h5py.h5pl as p; print(p.get(0).decode())"], env=env_with(None))
    default_dir = r.stdout.strip()
    if not os.path.isabs(default_dir):
        fail("libhdf5's default plugin path %r is not absolute" % default_dir)
    stage = os.path.join(work, "stage")
    e = env_with(None)
    e["DESTDIR"] = stage
    run(["cmake", "--install", build, "--component", "hdf5-plugin"], env=e)
    installed = []
    for top, _, files in os.walk(stage):
        installed += [os.path.relpath(os.path.join(top, n), stage) for n in files]
    # and into the plugin folder of each of Debian's MPI builds of libhdf5
    # present beside the serial one (ParaView links libhdf5_openmpi)
    folders = [default_dir]
    serial = os.path.dirname(default_dir)
    if os.path.basename(serial) == "serial":
        for flavour in ("openmpi", "mpich"):
            if os.path.isdir(os.path.join(os.path.dirname(serial), flavour)):
                folders.append(os.path.join(os.path.dirname(serial), flavour, "plugins"))
    expect = sorted(os.path.relpath(os.path.join(d, PLUGIN), "/") for d in folders)
    if sorted(installed) != expect:
        fail("the install step put %s into DESTDIR, expected only %s (libhdf5's default "
             "plugin path, and the MPI builds' beside it)" % (installed, expect))
    check_folder(os.path.join(stage, os.path.relpath(default_dir, "/")), "the installed plugin")
    print("test_h5py_plugin_install: OK: no plugin -> no read; copied and installed "
          "(into %s) plugin -> h5py and h5dump read the frame as exported" % default_dir)


main()
