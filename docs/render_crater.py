"""Render the last frame of a run's VTK series offscreen (grains as spheres of their radius, cut in half
through the axis to show the crater and the projectile). Usage: python docs/render_crater.py RUN_DIR OUT.png"""

import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pyvista as pv


def main(run_dir, out_png):
    run = Path(run_dir) / "vtk"
    entries = [d.attrib for d in ET.parse(run / "series.pvd").getroot().iter("DataSet")]
    last = [e for e in entries if e["file"].startswith("grains_")][-1]
    grains = pv.read(run / last["file"])
    grains = grains.extract_points(grains.points[:, 1] <= 0, adjacent_cells=False)  # the half y <= 0
    spheres = grains.glyph(scale="radius", geom=pv.Sphere(radius=1.0, theta_resolution=10, phi_resolution=10),
                           orient=False)
    p = pv.Plotter(off_screen=True, window_size=(1000, 700))
    p.add_mesh(spheres, scalars="radius", cmap="copper", show_scalar_bar=False)
    proj = [e["file"] for e in entries if e["file"].startswith("projectile_")]
    if proj:
        body = pv.read(run / proj[-1])
        p.add_mesh(pv.Sphere(radius=float(body.point_data["radius"][0]), center=body.points[0]), color="steelblue")
    # look at the cut face (y = 0) from +y
    p.camera_position = [(0.0, 0.17, 0.05), (0.0, 0.0, float(np.median(grains.points[:, 2]))), (0, 0, 1)]
    p.add_text(f"t = {float(last['timestep']):.3f} s", font_size=12)
    p.screenshot(out_png)


if __name__ == "__main__":
    main(*sys.argv[1:3])
