# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Granular temperature — the study's Fig. 6
#
# θ = (1/3)|u − ū|² (Eq. 14), ū the mean velocity of the grains in the same cell, on the vertical slice
# through the impact axis, at the grain snapshots taken during the impact, beside $a_y(t)$. The run with
# the highest drop height among the spin-free, frictional runs of `DEMWARP_RESULTS` (default `runs/paper`,
# relative to where Jupyter was started); figures go to `DEMWARP_RESULTS/figures`.
# It needs grain snapshots during the impact (`output.snapshot_every`).

# %%
import pathlib

import numpy as np

from demwarp import analysis, plot, results, workspace

RESULTS = workspace.results_dir("runs/paper")  # $DEMWARP_RESULTS, from where Jupyter was started
FIGURES = workspace.figures_dir(RESULTS)  # $DEMWARP_FIGURES, else RESULTS/figures
rows = [r for r in results.table(RESULTS) if r.get("spin", 0.0) == 0.0 and r["friction_grains"] > 0
        and "drop_height" in r]
run = max(rows, key=lambda r: r["drop_height"])
print("run:", run["name"], run["run"])

# %%
with results.open_result(pathlib.Path(run["run"])) as res:
    traj = res.trajectory()
    t0 = run["t_contact"]
    times = res.frame_times("grains")
    during = [k for k, t in enumerate(times) if t >= t0][:4]
    assert during, "no grain snapshot after the first contact: set output.snapshot_every"
    frames = [res.frame(k) for k in during]
r_max = float(frames[0]["radius"].max())
cell = 4 * r_max
x0 = frames[0]["x"]
extent = ((x0[:, 0].min(), x0[:, 0].max()), (x0[:, 2].min(), x0[:, 2].max()))
slices = [analysis.temperature_slice(f["x"], f["v"], cell, axis=1, at=0.0, thickness=2 * cell, extent=extent)
          for f in frames]
for f, (_, _, theta) in zip(frames, slices):
    print(f"t = {(f['time'] - t0) * 1e3:6.2f} ms after contact: max θ on the slice {np.nanmax(theta):.3g} m²/s²")

# %%
fig = plot.temperature_snapshots(slices, [f["time"] - t0 for f in frames], traj)
fig.savefig(FIGURES / "fig6_granular_temperature.png", dpi=130)
