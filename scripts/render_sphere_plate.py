"""Draws the von Mises stress of `cases/sphere_plate.toml` with ParaView, cut through the
sphere's axis: the picture in docs/cases.md.

    sph cases/sphere_plate.toml
    xvfb-run -a -s "-screen 0 1280x1024x24" pvpython scripts/render_sphere_plate.py

reads out/sphere_plate/sphere_plate.xdmf and writes docs/images/sphere_plate.png (the times
given, default 4 and 12 us, side by side). The XDMF index is what ParaView opens directly.
"""

import argparse
import pathlib

from paraview.simple import (Calculator, Clip, ColorBy, ConvertToPointCloud, CreateView,
                             GetColorTransferFunction, GetScalarBar, OpenDataFile, Render,
                             SaveScreenshot, Show, Text)

ROOT = pathlib.Path(__file__).resolve().parents[1]


def panel(reader, time, size):
    """A render view of the half y > 0 at `time`, seen from -y (its cut face nearest), coloured by von Mises stress in GPa."""
    view = CreateView("RenderView")
    view.ViewSize = size
    view.ViewTime = time
    view.OrientationAxesVisibility = 0
    view.Background = [1, 1, 1]
    view.UseColorPaletteForBackground = 0
    # The XDMF polyvertex topology comes in as points without cells: give each point a vertex
    # cell, so that the clip can keep whole particles.
    points = ConvertToPointCloud(Input=reader, CellGenerationMode="Vertex cells")
    gpa = Calculator(Input=points, ResultArrayName="von_mises_GPa", Function="von_mises*100")
    half = Clip(Input=gpa, ClipType="Plane")
    half.ClipType.Origin = [0.0, 0.0, 0.0]
    half.ClipType.Normal = [0.0, 1.0, 0.0]
    half.Crinkleclip = 1
    half.Invert = 0
    shown = Show(half, view)
    shown.SetRepresentationType("Points")
    shown.PointSize = 4
    ColorBy(shown, ("POINTS", "von_mises_GPa"))
    lut = GetColorTransferFunction("von_mises_GPa")
    lut.ApplyPreset("Viridis (matplotlib)", True)
    lut.RescaleTransferFunction(0.0, 2.0)
    bar = GetScalarBar(lut, view)
    bar.Title = "von Mises (GPa)"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    bar.Orientation = "Horizontal"
    bar.WindowLocation = "Lower Center"
    bar.Visibility = 1
    label = Text(Text=f"t = {time:g} us")
    text = Show(label, view)
    text.Color = [0, 0, 0]
    text.WindowLocation = "Upper Left Corner"
    Render(view)
    # After the first render, which places the camera around the data.
    view.CameraPosition = [0.0, -7.0, 0.1]
    view.CameraFocalPoint = [0.0, 0.0, 0.1]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraParallelProjection = 1
    view.CameraParallelScale = 1.1
    Render(view)
    return view


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--input", default=ROOT / "out" / "sphere_plate" / "sphere_plate.xdmf", type=pathlib.Path)
    parser.add_argument("--output", default=ROOT / "docs" / "images" / "sphere_plate.png", type=pathlib.Path)
    parser.add_argument("--times", default=[4.0, 12.0], type=float, nargs="+")
    args = parser.parse_args()
    reader = OpenDataFile(str(args.input))
    reader.UpdatePipelineInformation()
    size = [900, 600]
    for k, time in enumerate(args.times):
        view = panel(reader, time, size)
        SaveScreenshot(str(args.output.with_suffix(f".{k}.png")), view, ImageResolution=size)
    # Side by side, stitched with VTK's own image classes.
    from vtkmodules.vtkIOImage import vtkPNGReader, vtkPNGWriter
    from vtkmodules.vtkFiltersCore import vtkImageAppend
    append = vtkImageAppend()
    append.SetAppendAxis(0)
    parts = []
    for k in range(len(args.times)):
        part = vtkPNGReader()
        part.SetFileName(str(args.output.with_suffix(f".{k}.png")))
        part.Update()
        parts.append(part)
        append.AddInputConnection(part.GetOutputPort())
    writer = vtkPNGWriter()
    writer.SetFileName(str(args.output))
    writer.SetInputConnection(append.GetOutputPort())
    writer.Write()
    for k in range(len(args.times)):
        args.output.with_suffix(f".{k}.png").unlink()
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
