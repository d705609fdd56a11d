"""Renders a run's particles (from its own particles.xdmf) coloured by pressure, with ParaView, to a PNG large
enough to read the field: the snapshot figures of doc/validation.md.

  xvfb-run -a pvbatch scripts/render_snapshot.py RUN/particles.xdmf OUT.png [--time T] [--slab Y0 Y1]
         [--range PMIN PMAX] [--size W H] [--solids] [--title TEXT]

2D runs are drawn in their x-y plane. 3D runs are drawn as the slab Y0 <= y <= Y1 seen along +y (a mid-plane
section; the whole set without --slab). Fluid only, unless --solids (walls and dummies in grey). The snapshot
nearest T is used (the last without --time). Needs Debian's paraview and xvfb packages.
"""
import argparse

from paraview.simple import (XDMFReader, Threshold, Clip, Show, GetActiveViewOrCreate, ColorBy,
                             GetColorTransferFunction, GetScalarBar, Render, SaveScreenshot, Text)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("xdmf")
    ap.add_argument("png")
    ap.add_argument("--time", type=float, default=None)
    ap.add_argument("--slab", type=float, nargs=2, default=None)
    ap.add_argument("--range", type=float, nargs=2, default=None)
    ap.add_argument("--size", type=int, nargs=2, default=[1600, 1000])
    ap.add_argument("--solids", action="store_true")
    ap.add_argument("--title", default=None)
    ap.add_argument("--point-size", type=float, default=None)
    args = ap.parse_args()

    reader = XDMFReader(FileNames=[args.xdmf])
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    t = times[-1] if args.time is None else min(times, key=lambda v: abs(v - args.time))
    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = args.size
    view.ViewTime = t
    view.OrientationAxesVisibility = 0
    view.Background = [1, 1, 1]
    try:
        view.UseColorPaletteForBackground = 0
    except AttributeError:
        pass

    def kinds(lo, hi):
        th = Threshold(Input=reader)
        th.Scalars = ["POINTS", "kind"]
        try:
            th.LowerThreshold, th.UpperThreshold = lo, hi
        except AttributeError:
            th.ThresholdRange = [lo, hi]
        return th

    def slab(src):
        if args.slab is None:
            return src
        lo = Clip(Input=src)
        lo.ClipType = "Plane"
        lo.ClipType.Origin = [0, args.slab[0], 0]
        lo.ClipType.Normal = [0, -1, 0]
        hi = Clip(Input=lo)
        hi.ClipType = "Plane"
        hi.ClipType.Origin = [0, args.slab[1], 0]
        hi.ClipType.Normal = [0, 1, 0]
        return hi

    fluid = slab(kinds(0, 0))
    fluid.UpdatePipeline(t)
    bounds = reader.GetDataInformation().GetBounds()
    three_d = bounds[5] - bounds[4] > 1e-12
    extent = max(bounds[1] - bounds[0], bounds[3] - bounds[2], bounds[5] - bounds[4])
    n = max(1, fluid.GetDataInformation().GetNumberOfPoints())
    disp = Show(fluid, view)
    disp.SetRepresentationType("Points")
    disp.PointSize = args.point_size or max(2.0, min(12.0, 0.8 * args.size[0] / (n ** (0.5 if not three_d else 0.34) * 2.5)))
    ColorBy(disp, ("POINTS", "pressure"))
    lut = GetColorTransferFunction("pressure")
    lut.ApplyPreset("Jet", True)
    if args.range:
        lut.RescaleTransferFunction(args.range[0], args.range[1])
    else:
        disp.RescaleTransferFunctionToDataRange(False, True)
    bar = GetScalarBar(lut, view)
    bar.Title = "pressure [Pa]"
    bar.ComponentTitle = ""
    bar.TitleColor = bar.LabelColor = [0, 0, 0]
    bar.Visibility = 1
    if args.solids:
        solids = slab(kinds(1, 2))
        sd = Show(solids, view)
        sd.SetRepresentationType("Points")
        sd.PointSize = disp.PointSize
        ColorBy(sd, None)
        sd.AmbientColor = sd.DiffuseColor = [0.6, 0.6, 0.6]
    text = Text(Text=(args.title + ", " if args.title else "") + "t = %.3f s" % t)
    td = Show(text, view)
    td.Color = [0, 0, 0]
    td.FontSize = 14
    cx, cy, cz = [(bounds[2 * k] + bounds[2 * k + 1]) / 2 for k in range(3)]
    view.CameraFocalPoint = [cx, cy, cz]
    if three_d:  # look along +y: x to the right, z up
        view.CameraPosition = [cx, cy - 10 * extent, cz]
        view.CameraViewUp = [0, 0, 1]
    else:
        view.CameraPosition = [cx, cy, cz + 10 * extent]
        view.CameraViewUp = [0, 1, 0]
    view.CameraParallelProjection = 1
    Render(view)
    view.ResetCamera()
    SaveScreenshot(args.png, view, ImageResolution=args.size)
    print("wrote %s (t = %.4g s, %d fluid points shown)" % (args.png, t, fluid.GetDataInformation().GetNumberOfPoints()))


if __name__ == "__main__":
    main()
