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
# # Spinning projectiles — the study's Figs. 8, 9 and 10
#
# Penetration depth δ and total revolution angle α against $K_\omega/K_v$ for spins about the vertical and a
# horizontal axis (Figs. 8, 10; the spin-free run at the same drop height is the $K_\omega/K_v = 0$ point of
# both series), and the crater of the fastest-spinning run seen from above, coloured by height (Fig. 9).
# Reads `DEMWARP_RESULTS` (default `runs/paper`, relative to where Jupyter was started); figures go to
# `DEMWARP_RESULTS/figures`.

# %%
import pathlib

from demwarp import analysis, plot, results, workspace

RESULTS = workspace.results_dir("runs/paper")  # $DEMWARP_RESULTS, from where Jupyter was started
FIGURES = workspace.figures_dir(RESULTS)  # $DEMWARP_FIGURES, else RESULTS/figures
rows = [r for r in results.table(RESULTS) if "drop_height" in r and r["friction_grains"] > 0]
spinning = [r for r in rows if r["spin"] > 0]
assert spinning, "no spinning impact among the runs"
h = spinning[0]["drop_height"]
table = [r for r in spinning if r["drop_height"] == h]
for base in [r for r in rows if r["spin"] == 0 and r["drop_height"] == h][:1]:
    for axis in sorted({r["spin_axis_label"] for r in table}):
        table.append({**base, "spin_axis_label": axis, "revolution_angle": 0.0})
for r in sorted(table, key=lambda r: (r["spin_axis_label"], r["spin_ratio"])):
    print(f"{r['spin_axis_label']:>10}  K_w/K_v = {r['spin_ratio']:.2f}  δ = {r['penetration_depth'] * 1e3:.2f} mm  "
          f"α = {r.get('revolution_angle', float('nan')):.0f}°")

# %%
fig = plot.spin(table)
fig.savefig(FIGURES / "fig8_10_spin.png", dpi=130)

# %%
fastest = max(spinning, key=lambda r: r["spin_ratio"])
with results.open_result(pathlib.Path(fastest["run"])) as res:
    f = res.frame(-1)
    container = res.container
d_max = 2 * float(f["radius"].max())
mx, my, heights = analysis.surface_height_map(f["x"], f["radius"], container, cell=d_max, margin=d_max)
fig = plot.crater_top_view(mx, my, heights, surface_height=fastest["surface_height"])
fig.savefig(FIGURES / "fig9_crater_top_view.png", dpi=130)
