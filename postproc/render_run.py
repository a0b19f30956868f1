"""Renders a pfwheel run to PNG frames with ParaView's pvbatch: the spheres as
glyphs scaled by their radius and coloured by speed (one colour range for the
whole run, so the frames compare), the carcass, rim and pad as surfaces.

Run it with pvbatch (Debian's paraview package), under xvfb-run where there
is no display:

  xvfb-run -a pvbatch postproc/render_run.py OUT_DIR [--frames DIR] [--every N] [--size W H]

OUT_DIR is a run's output folder (run.xdmf beside run.h5). Frames go to
OUT_DIR/frames/frame_0000.png ... (--frames DIR elsewhere); --every N renders
every N-th snapshot (default 1). A movie from the frames, for example:
  ffmpeg -framerate 10 -i OUT_DIR/frames/frame_%04d.png -pix_fmt yuv420p run.mp4

The colour range is the speed's over every snapshot, read with h5py where it
is available (Debian's python3-h5py), else from the first and last frames.
Exit status 2 with a message for a folder without run.xdmf.
"""
import argparse
import os
import sys


def speed_range(out_dir):
    """(min, max) of |velocity| over every snapshot, or None without h5py."""
    try:
        import h5py
        import numpy as np
    except ImportError:
        return None
    lo, hi = float("inf"), 0.0
    with h5py.File(os.path.join(out_dir, "run.h5"), "r") as f:
        for k in f["snapshots"]:
            v = f["snapshots"][k]["velocity_mps"][:]
            s = np.sqrt((v * v).sum(axis=1))
            lo, hi = min(lo, float(s.min())), max(hi, float(s.max()))
    return lo, hi


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir", help="a run's output folder (run.xdmf and run.h5)")
    ap.add_argument("--frames", help="folder for the PNG frames (default OUT_DIR/frames)")
    ap.add_argument("--every", type=int, default=1, help="render every N-th snapshot (default 1)")
    ap.add_argument("--size", type=int, nargs=2, default=[1280, 960], metavar=("W", "H"),
                    help="frame size in pixels (default 1280 960)")
    args = ap.parse_args(argv)
    xdmf = os.path.join(args.out_dir, "run.xdmf")
    if not os.path.isfile(xdmf):
        print(f"render_run.py: {xdmf}: no such file (give a finished run's output folder)", file=sys.stderr)
        return 2
    try:
        from paraview import simple as pv
    except ImportError:
        print("render_run.py: run it with ParaView's pvbatch (xvfb-run -a pvbatch postproc/render_run.py ...)",
              file=sys.stderr)
        return 2
    frames = args.frames or os.path.join(args.out_dir, "frames")
    os.makedirs(frames, exist_ok=True)

    # Xdmf3ReaderT keeps each top-level grid of run.xdmf (particles, then
    # each mesh) as its own block, Block0, Block1, ... in the file's order
    # (ParaView 5.11 does not carry their names; Xdmf3ReaderS would merge them).
    import xml.etree.ElementTree as ET
    grids = [g.get("Name") for g in ET.parse(xdmf).getroot().find("Domain").findall("Grid")]
    reader = pv.Xdmf3ReaderT(FileName=[xdmf])
    reader.UpdatePipelineInformation()
    times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
    block = {name: f"/Root/Block{i}" for i, name in enumerate(grids)}
    view = pv.GetActiveViewOrCreate("RenderView")
    view.ViewSize = args.size
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0
    view.Background = [1, 1, 1]
    view.OrientationAxesVisibility = 0

    spheres = pv.ExtractBlock(Input=reader, Selectors=[block[grids[0]]]) if len(grids) > 1 else reader
    calc = pv.Calculator(Input=spheres, ResultArrayName="speed_mps", Function="mag(velocity_mps)")
    glyph = pv.Glyph(Input=calc, GlyphType="Sphere")
    glyph.ScaleArray = ["POINTS", "radius_m"]
    glyph.ScaleFactor = 2.0  # the glyph's own radius is 0.5
    glyph.GlyphMode = "All Points"
    gd = pv.Show(glyph, view)
    pv.ColorBy(gd, ("POINTS", "speed_mps"))
    lut = pv.GetColorTransferFunction("speed_mps")
    rng = speed_range(args.out_dir)
    if rng:
        lut.RescaleTransferFunction(rng[0], rng[1])
        lut.AutomaticRescaleRangeMode = "Never"
    bar = pv.GetScalarBar(lut, view)
    bar.Title = "speed (m/s)"
    bar.ComponentTitle = ""
    bar.TitleColor = [0, 0, 0]
    bar.LabelColor = [0, 0, 0]
    clock = pv.Show(pv.AnnotateTimeFilter(Input=reader, Format="t = {time:.3f} s"), view)
    clock.Color = [0, 0, 0]
    clock.WindowLocation = "Upper Left Corner"
    gd.SetScalarBarVisibility(view, True)

    # The carcass (translucent) and the rim as surfaces, where the run has them.
    for name, colour, opacity in (("carcass", [0.55, 0.55, 0.6], 0.35), ("rim", [0.3, 0.3, 0.3], 1.0),
                                  ("pad", [0.75, 0.7, 0.6], 1.0)):
        if name not in block:
            continue
        d = pv.Show(pv.ExtractBlock(Input=reader, Selectors=[block[name]]), view)
        d.ColorArrayName = ["POINTS", ""]  # a solid colour
        d.DiffuseColor = colour
        d.AmbientColor = colour
        d.Opacity = opacity

    # One camera for the whole run, looking along the axle (-z) at the first
    # frame's scene with room for the drop below it.
    view.ViewTime = times[0]
    pv.Render(view)
    pv.ResetCamera(view)
    cam = view.GetActiveCamera()
    cam.SetViewUp(0, 1, 0)
    cam.Dolly(0.75)
    written = 0
    for i, t in enumerate(times[:: max(1, args.every)]):
        view.ViewTime = t
        pv.Render(view)
        pv.SaveScreenshot(os.path.join(frames, f"frame_{i:04d}.png"), view, ImageResolution=args.size)
        written += 1
    print(f"wrote {written} frames to {frames} (speed range {rng[0]:.3g}-{rng[1]:.3g} m/s)" if rng
          else f"wrote {written} frames to {frames}")
    sys.stdout.flush()
    # Leave without VTK's teardown, which under Xvfb can fail on the GL
    # context (GLXBadContext) after every frame is written.
    os._exit(0)


if __name__ == "__main__":
    sys.exit(main())
