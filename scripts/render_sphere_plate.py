"""Draws the von Mises stress of a sphere-onto-plate impact with ParaView, cut through the
sphere's path: the pictures of `cases/sphere_plate.toml` and `cases/impact3d.toml` in the README.

    sph cases/sphere_plate.toml
    xvfb-run -a -s "-screen 0 1280x1024x24" pvpython scripts/render_sphere_plate.py
    sph cases/impact3d.toml
    xvfb-run -a -s "-screen 0 1280x1024x24" pvpython scripts/render_sphere_plate.py --scene impact3d

reads out/<scene>/<scene>.xdmf and writes docs/images/<scene>.png (the scene's times side by
side, or those of --times). The XDMF index is what ParaView opens directly.
"""

import argparse
import pathlib

from paraview.simple import (Calculator, Clip, ColorBy, ConvertToPointCloud, CreateView,
                             GetColorTransferFunction, GetScalarBar, OpenDataFile, Render,
                             SaveScreenshot, Show, Text)

ROOT = pathlib.Path(__file__).resolve().parents[1]

# Per scene: the times drawn (us), the cut (the half on the normal's side is kept, its cut face
# towards the camera), the camera, and the colour range (GPa).
SCENES = {
    # Along -z onto the plate; cut at y = 0, seen from -y.
    "sphere_plate": dict(times=[4.0, 12.0], normal=[0.0, 1.0, 0.0], position=[0.0, -7.0, 0.1],
                         focus=[0.0, 0.0, 0.1], up=[0.0, 0.0, 1.0], scale=1.1, range=2.0,
                         bar=("Horizontal", "Lower Center")),
    # Along +x (to the right) through the plate; cut at z = 0, seen from +z.
    "impact3d": dict(times=[2.0, 8.0], normal=[0.0, 0.0, -1.0], position=[1.0, 0.0, 8.0],
                     focus=[1.0, 0.0, 0.0], up=[0.0, 1.0, 0.0], scale=2.3, range=1.0,
                     bar=("Vertical", "Lower Right Corner")),
}


def panel(reader, time, size, scene):
    """A render view of the half on the side of `scene`'s normal at `time`, its cut face towards the camera, coloured by von Mises stress in GPa."""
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
    half.ClipType.Normal = scene["normal"]
    half.Crinkleclip = 1
    half.Invert = 0
    shown = Show(half, view)
    shown.SetRepresentationType("Points")
    shown.PointSize = 4
    ColorBy(shown, ("POINTS", "von_mises_GPa"))
    lut = GetColorTransferFunction("von_mises_GPa")
    lut.ApplyPreset("Viridis (matplotlib)", True)
    lut.RescaleTransferFunction(0.0, scene["range"])
    bar = GetScalarBar(lut, view)
    bar.Title = "von Mises (GPa)"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    bar.Orientation, bar.WindowLocation = scene["bar"]
    bar.Visibility = 1
    label = Text(Text=f"t = {time:g} us")
    text = Show(label, view)
    text.Color = [0, 0, 0]
    text.WindowLocation = "Upper Left Corner"
    Render(view)
    # After the first render, which places the camera around the data.
    view.CameraPosition = scene["position"]
    view.CameraFocalPoint = scene["focus"]
    view.CameraViewUp = scene["up"]
    view.CameraParallelProjection = 1
    view.CameraParallelScale = scene["scale"]
    Render(view)
    return view


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default="sphere_plate", choices=sorted(SCENES))
    parser.add_argument("--input", type=pathlib.Path, help="default out/<scene>/<scene>.xdmf")
    parser.add_argument("--output", type=pathlib.Path, help="default docs/images/<scene>.png")
    parser.add_argument("--times", type=float, nargs="+", help="default: the scene's")
    args = parser.parse_args()
    scene = SCENES[args.scene]
    args.input = args.input or ROOT / "out" / args.scene / f"{args.scene}.xdmf"
    args.output = args.output or ROOT / "docs" / "images" / f"{args.scene}.png"
    args.times = args.times or scene["times"]
    reader = OpenDataFile(str(args.input))
    reader.UpdatePipelineInformation()
    size = [900, 600]
    for k, time in enumerate(args.times):
        view = panel(reader, time, size, scene)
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
