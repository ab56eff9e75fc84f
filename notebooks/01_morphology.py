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
# # Crater morphology — the study's Figs. 2 and 3
#
# Crater diameter $D_c$ and penetration depth δ against the total drop height $H = h + δ$, one series per
# packing fraction, beside the correlations of Uehara et al. (Eqs. 7-8) and Seguin et al. (Eq. 11); then the
# collapse δ φ^{9/2}. Reads every `result.h5` under `DEMWARP_RESULTS` (default `runs/paper`, the full-scale
# runs; relative to where Jupyter was started); the measures come from `/results` (computed by
# `demwarp.analysis`). Figures go to `DEMWARP_RESULTS/figures` (or `DEMWARP_FIGURES`).

# %%
import pathlib

import numpy as np

from demwarp import analysis, plot, results, workspace

RESULTS = workspace.results_dir("runs/paper")  # $DEMWARP_RESULTS, from where Jupyter was started
FIGURES = workspace.figures_dir(RESULTS)  # $DEMWARP_FIGURES, else RESULTS/figures
rows = results.table(RESULTS)
print(f"{len(rows)} finished runs under {RESULTS}")

# %% [markdown]
# Impacts without spin, with the grains' friction on (the study's Figs. 2-3 runs).

# %%
morph = [r for r in rows if r.get("spin", 0.0) == 0.0 and r["friction_grains"] > 0
         and np.isfinite(r.get("crater_diameter", np.nan))]
assert morph, "no frictional, spin-free impact with a crater among the runs"
with results.open_result(pathlib.Path(morph[0]["run"])) as first:
    rho = first.grain_density()
    spec = first.impact_spec()
    rho_p = first.scene.materials[spec.material].density
for r in sorted(morph, key=lambda r: (r["packing_fraction"], r["drop_height"])):
    big_h = r["drop_height"] + r["penetration_depth"]
    delta_u = analysis.uehara_depth(rho_p, rho, plot.MU_REP, spec.diameter, big_h)
    d_u = analysis.uehara_crater_diameter(rho_p, rho, plot.MU_REP, spec.diameter, big_h)
    print(f"{r['name']:>28}  φ={r['packing_fraction']:.3f}  h={r['drop_height']:.3f} m  "
          f"δ={r['penetration_depth'] * 1e3:6.2f} mm (Uehara {delta_u * 1e3:6.2f})  "
          f"D_c={r['crater_diameter'] * 1e3:6.1f} mm (Uehara {d_u * 1e3:6.1f})")

# %%
fig = plot.morphology(morph, grain_density=rho, projectile_density=rho_p, projectile_diameter=spec.diameter)
fig.savefig(FIGURES / "fig2_morphology.png", dpi=130)

# %%
fig = plot.depth_collapse(morph)
fig.savefig(FIGURES / "fig3_depth_collapse.png", dpi=130)
