"""Run by pvpython (ParaView's own Python, Debian package python3-paraview)
from heavy_paraview_xdmf.sh: opens RUNDIR/output/frames.xmf with ParaView's
"XDMF Reader" and writes what it sees as JSON, for the test to compare with
h5py. With a PNG path, also renders the last frame (spheres coloured by
species, the drum's axis horizontal) into it.

    pvpython --force-offscreen-rendering paraview_xdmf_check.py XMF OUT.json PARTICLE [PNG]
"""
import json
import sys

from paraview import servermanager as sm
from paraview.simple import (ColorBy, CreateView, Delete, GetColorTransferFunction, GetScalarBar, Glyph,
                             Render, SaveScreenshot, Show, XDMFReader)

xmf, out, particle = sys.argv[1], sys.argv[2], int(sys.argv[3])
png = sys.argv[4] if len(sys.argv) > 4 else None

reader = XDMFReader(FileNames=[xmf])
times = list(reader.TimestepValues)
frames = []
for t in times:
    reader.UpdatePipeline(t)
    data = sm.Fetch(reader)
    grid = data.GetBlock(0) if data.IsA("vtkMultiBlockDataSet") else data
    pd = grid.GetPointData()
    names = [pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())]
    frame = {"time": t, "points": grid.GetNumberOfPoints(), "arrays": sorted(names),
             "position": list(grid.GetPoint(particle))}
    for name in ("species", "diameter", "id"):
        if name in names:
            frame[name] = pd.GetArray(name).GetValue(particle)
    if "velocity" in names:
        frame["velocity"] = list(pd.GetArray("velocity").GetTuple3(particle))
    frames.append(frame)
with open(out, "w") as f:
    json.dump({"times": times, "frames": frames}, f)

if png:
    reader.UpdatePipeline(times[-1])
    view = CreateView("RenderView")
    view.ViewSize = [1200, 700]
    view.ViewTime = times[-1]
    view.UseColorPaletteForBackground = 0
    view.Background = [1, 1, 1]
    view.OrientationAxesVisibility = 1
    glyph = Glyph(Input=reader, GlyphType="Sphere")
    glyph.ScaleArray = ["POINTS", "diameter"]
    glyph.ScaleFactor = 1.0
    glyph.GlyphMode = "All Points"
    glyph.GlyphType.ThetaResolution = 16
    glyph.GlyphType.PhiResolution = 12
    shown = Show(glyph, view)
    ColorBy(shown, ("POINTS", "species"))
    lut = GetColorTransferFunction("species")
    # species 0, 1, 2 (b, m, s): Okabe-Ito orange, sky blue, bluish green
    lut.InterpretValuesAsCategories = 1
    lut.Annotations = ["0", "b", "1", "m", "2", "s"]
    lut.IndexedColors = [0.902, 0.624, 0.0, 0.337, 0.706, 0.914, 0.0, 0.620, 0.451]
    shown.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(lut, view)
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    view.OrientationAxesLabelColor = [0, 0, 0]
    # from the side, slightly above: the drum's axis z runs left to right
    zc = 0.5 * (grid.GetBounds()[4] + grid.GetBounds()[5])
    view.CameraPosition = [-60, 15, zc]
    view.CameraFocalPoint = [0, -3, zc]
    view.CameraViewUp = [0, 1, 0]
    view.ResetCamera()
    view.GetActiveCamera().Dolly(1.8)
    Render(view)
    SaveScreenshot(png, view, ImageResolution=[1200, 700])
    Delete(glyph)
