"""A ParaView scene of a demwarp run, run by ParaView's own Python (``pvbatch``/``pvpython``), not by demwarp's:

    pvbatch view_state.py RUN [--state FILE] [--png FILE] [--time T] [--size W H]

Reads ``RUN/vtk/series.pvd`` and shows the grains as spheres of their true radius (*Point Gaussian*, scaled by
``radius``, no scale function) coloured by speed [m/s], the projectile as a steel-grey sphere and the container as a
translucent surface; saves the ParaView state (default ``RUN/view.pvsm``: ``paraview --state=RUN/view.pvsm``
reopens it) and, with ``--png``, a picture at time ``T`` (default: the last). ``python -m demwarp.view`` runs it.
Imports only ParaView and the standard library.
"""

import argparse
import os
import sys


def build(run, time=None, size=(1600, 1000)):
    """Open the run's series and set up the view; returns (view, the time shown [s])."""
    import paraview.simple as ps

    series = ps.PVDReader(registrationName="series.pvd", FileName=os.path.join(run, "vtk", "series.pvd"))
    series.UpdatePipelineInformation()
    times = list(series.TimestepValues) if hasattr(series.TimestepValues, "__len__") else [series.TimestepValues]
    view = ps.CreateView("RenderView")
    view.ViewSize = list(size)
    view.OrientationAxesVisibility = 1
    view.Background = [1.0, 1.0, 1.0]
    if hasattr(view, "UseColorPaletteForBackground"):
        view.UseColorPaletteForBackground = 0

    shown = times[-1] if time is None else min(times, key=lambda t: abs(t - time))
    view.ViewTime = shown

    def block(name):
        return ps.ExtractBlock(registrationName=name, Input=series, Selectors=[f"/Root/{name}"])

    grains_block = block("grains")
    grains = ps.Show(grains_block, view)
    _as_spheres(grains)
    ps.ColorBy(grains, ("POINTS", "velocity", "Magnitude"))
    lut = ps.GetColorTransferFunction("velocity")
    lut.ApplyPreset("Viridis (matplotlib)", True)
    bar = ps.GetScalarBar(lut, view)
    bar.Title, bar.ComponentTitle = "speed [m/s]", ""
    bar.TitleColor = bar.LabelColor = [0.1, 0.1, 0.1]
    grains.SetScalarBarVisibility(view, True)

    projectile = ps.Show(block("projectile"), view)
    _as_spheres(projectile)
    projectile.ColorArrayName = ["POINTS", ""]
    projectile.AmbientColor = projectile.DiffuseColor = [0.55, 0.57, 0.6]

    walls = block("container")
    grains_block.UpdatePipeline(shown)
    bottom, top = grains_block.GetDataInformation().GetBounds()[4:6]
    if top >= bottom > -1e30:  # the walls to 1.3 times the grains' top at that time (the file's: as high as the cloud)
        walls = ps.Clip(registrationName="container below the rim", Input=walls, ClipType="Plane")
        walls.ClipType.Origin, walls.ClipType.Normal, walls.Invert = [0.0, 0.0, 1.3 * top], [0.0, 0.0, 1.0], 1
    container = ps.Show(walls, view)
    container.Representation = "Surface"
    container.ColorArrayName = ["POINTS", ""]
    container.DiffuseColor = [0.75, 0.78, 0.82]
    container.Opacity = 0.25

    scene = ps.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = shown
    view.ViewTime = shown
    grains.RescaleTransferFunctionToDataRange(False, True)  # (the colours span the speeds of the time shown)
    _aim(view, grains_block, shown)
    ps.SetActiveView(view)
    return view, shown


def _aim(view, grains, time, elevation=35.0, azimuth=-30.0):
    """Look at the grains' bounding box from above its rim: ``elevation`` [deg] above the horizontal, z up."""
    import math

    grains.UpdatePipeline(time)
    x0, x1, y0, y1, z0, z1 = grains.GetDataInformation().GetBounds()
    centre = [(x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2]
    size = max(x1 - x0, y1 - y0, z1 - z0)
    distance = 2.2 * size
    el, az = math.radians(elevation), math.radians(azimuth)
    view.CameraFocalPoint = centre
    view.CameraPosition = [centre[0] + distance * math.cos(el) * math.sin(az),
                           centre[1] - distance * math.cos(el) * math.cos(az), centre[2] + distance * math.sin(el)]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraViewAngle = 30.0


def _as_spheres(display):
    """Point Gaussian spheres of each point's ``radius`` [m] (no scale function: the radius as it is)."""
    display.Representation = "Point Gaussian"
    display.ShaderPreset = "Sphere"
    display.ScaleByArray = 1
    display.SetScaleArray = ["POINTS", "radius"]
    display.UseScaleFunction = 0
    display.GaussianRadius = 1.0


def main(argv=None):
    p = argparse.ArgumentParser(prog="view_state.py")
    p.add_argument("run")
    p.add_argument("--state")
    p.add_argument("--png")
    p.add_argument("--time", type=float)
    p.add_argument("--size", type=int, nargs=2, default=(1600, 1000))
    a = p.parse_args(argv)
    import paraview.simple as ps

    view, shown = build(os.path.abspath(a.run), a.time, a.size)
    state = a.state or os.path.join(a.run, "view.pvsm")
    ps.SaveState(state)
    print(f"state: {state}")
    if a.png:
        ps.Render(view)
        ps.SaveScreenshot(a.png, view, ImageResolution=list(a.size))
        print(f"picture: {a.png} (t = {shown:.4f} s)")
    return 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    os._exit(code)  # (Debian's pvbatch under Xvfb can fail in its OpenGL teardown after the files are written)
