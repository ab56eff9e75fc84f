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
# # Projectile dynamics — the study's Figs. 4 and 5
#
# The deceleration $a_y = F_{c,y}/m_p - g$ against time from the first contact, the peak deceleration against
# $V_p^2$, and the vertical velocity with a zoom on the rebound. Reads `DEMWARP_RESULTS` (default
# `runs/paper`, relative to where Jupyter was started); figures go to `DEMWARP_RESULTS/figures`.

# %%
import pathlib

from demwarp import plot, results, workspace

RESULTS = workspace.results_dir("runs/paper")  # $DEMWARP_RESULTS, from where Jupyter was started
FIGURES = workspace.figures_dir(RESULTS)  # $DEMWARP_FIGURES, else RESULTS/figures
rows = [r for r in results.table(RESULTS) if r.get("spin", 0.0) == 0.0 and r["friction_grains"] > 0
        and "drop_height" in r]
rows.sort(key=lambda r: r["drop_height"])
assert rows, "no frictional, spin-free impact among the runs"

# %%
trajectories, labels = [], []
for r in rows:
    with results.open_result(pathlib.Path(r["run"])) as res:
        trajectories.append(res.trajectory())
    labels.append(f"h = {r['drop_height']:.3g} m, φ = {r['packing_fraction']:.3f}")
    print(f"{r['name']:>28}  a_peak = {r['peak_deceleration'] / 9.81:7.1f} g  δ = {r['penetration_depth'] * 1e3:.2f} mm"
          f"  t_c = {r['stopping_time'] * 1e3:.1f} ms  rebound = {r['rebound'] * 1e6:.0f} µm")

# %%
fig = plot.deceleration(trajectories, labels, drop_heights=[r["drop_height"] for r in rows],
                        peaks=[r["peak_deceleration"] for r in rows])
fig.savefig(FIGURES / "fig4_deceleration.png", dpi=130)

# %%
fig = plot.velocity(trajectories, labels)
fig.savefig(FIGURES / "fig5_velocity.png", dpi=130)
