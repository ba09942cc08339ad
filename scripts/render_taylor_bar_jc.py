"""Draws the Johnson-Cook Taylor bar at 80 us with ParaView, cut through its axis: the
temperature and the plastic strain side by side (docs/validation.md's picture).

    sph cases/taylor_bar_jc.toml
    xvfb-run -a -s "-screen 0 1280x1024x24" pvpython scripts/render_taylor_bar_jc.py [OUT]

reads OUT/taylor_bar_jc.xdmf (default out/taylor_bar_jc) and writes
docs/images/taylor_bar_jc.png.
"""

import pathlib
import sys

from paraview.simple import (Calculator, Clip, ColorBy, ConvertToPointCloud, CreateView,
                             GetAnimationScene, GetColorTransferFunction, GetScalarBar,
                             OpenDataFile, Render, SaveScreenshot, Show, Text, AssignViewToLayout,
                             CreateLayout)

ROOT = pathlib.Path(__file__).resolve().parents[1]

# Per panel: the array, its formula from the snapshot's fields, its title and colour range.
PANELS = [
    ("temperature_C", "temperature-273.15", "temperature (C)", (20.0, 700.0), "Inferno (matplotlib)"),
    ("plastic_strain", "plastic_strain", "plastic strain", (0.0, 2.0), "Viridis (matplotlib)"),
]


def panel(reader, time, name, formula, title, bounds, preset):
    view = CreateView("RenderView")
    view.ViewSize = [520, 900]
    view.ViewTime = time
    view.OrientationAxesVisibility = 0
    view.Background = [1, 1, 1]
    view.UseColorPaletteForBackground = 0
    points = ConvertToPointCloud(Input=reader, CellGenerationMode="Vertex cells")
    field = Calculator(Input=points, ResultArrayName=name, Function=formula)
    half = Clip(Input=field, ClipType="Plane")
    half.ClipType.Origin = [0.0, 0.0, 0.0]
    half.ClipType.Normal = [0.0, 1.0, 0.0]
    half.Crinkleclip = 1
    shown = Show(half, view)
    shown.SetRepresentationType("Points")
    shown.PointSize = 5
    ColorBy(shown, ("POINTS", name))
    lut = GetColorTransferFunction(name)
    lut.ApplyPreset(preset, True)
    lut.RescaleTransferFunction(*bounds)
    bar = GetScalarBar(lut, view)
    bar.Title = title
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    bar.Orientation, bar.WindowLocation = "Horizontal", "Upper Center"
    bar.Visibility = 1
    label = Text(Text=f"t = {time:g} us")
    text = Show(label, view)
    text.Color = [0, 0, 0]
    text.WindowLocation = "Upper Left Corner"
    Render(view)
    view.CameraPosition = [0.0, -8.0, 1.3]
    view.CameraFocalPoint = [0.0, 0.0, 1.3]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraParallelProjection = 1
    view.CameraParallelScale = 1.55
    Render(view)
    return view


def main():
    out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "out" / "taylor_bar_jc"
    reader = OpenDataFile(str(out / "taylor_bar_jc.xdmf"))
    times = reader.TimestepValues
    last = times[-1] if isinstance(times, (list, tuple)) else times
    layout = CreateLayout("taylor")
    views = [panel(reader, last, *p) for p in PANELS]
    layout.SplitHorizontal(0, 0.5)
    for k, v in enumerate(views):
        AssignViewToLayout(view=v, layout=layout, hint=k + 1)
    target = ROOT / "docs" / "images" / "taylor_bar_jc.png"
    SaveScreenshot(str(target), layout, ImageResolution=[1040, 900])
    print(f"wrote {target}")


main()
