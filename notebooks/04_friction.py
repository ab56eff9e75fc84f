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
# # Friction cases — the study's Fig. 7
#
# The projectile's depth and velocity for the frictional bed, the frictionless bed (every μ and μ_r zero) and
# the partly frictionless one (grain-projectile contacts without friction), at the same drop height. Reads
# `DEMWARP_RESULTS` (default `runs/paper`, relative to where Jupyter was started); figures go to
# `DEMWARP_RESULTS/figures`.

# %%
import pathlib

from demwarp import plot, results, workspace

RESULTS = workspace.results_dir("runs/paper")  # $DEMWARP_RESULTS, from where Jupyter was started
FIGURES = workspace.figures_dir(RESULTS)  # $DEMWARP_FIGURES, else RESULTS/figures


def case(r):
    grains, projectile = r["friction_grains"], r["friction_projectile"]
    if grains == 0 and projectile == 0:
        return "frictionless"
    if projectile == 0:
        return "grain-projectile frictionless"
    if grains == 0:
        return "grain-grain frictionless"
    return "frictional"


rows = [r for r in results.table(RESULTS) if r.get("spin", 0.0) == 0.0 and "drop_height" in r]
heights = {}
for r in rows:
    heights.setdefault(round(r["drop_height"], 4), set()).add(case(r))
h = max(heights, key=lambda k: (len(heights[k]), k))  # the drop height with the most friction cases
chosen = {}
for r in rows:
    if round(r["drop_height"], 4) == h:
        chosen.setdefault(case(r), r)
print(f"h = {h} m:", {k: v["name"] for k, v in chosen.items()})

# %%
trajectories, labels = [], []
for label, r in sorted(chosen.items()):
    with results.open_result(pathlib.Path(r["run"])) as res:
        trajectories.append(res.trajectory())
    labels.append(label)
    print(f"{label:>30}: δ = {r['penetration_depth'] * 1e3:.2f} mm, D_c = {r['crater_diameter'] * 1e3:.1f} mm, "
          f"rebound = {r['rebound'] * 1e6:.0f} µm")
fig = plot.friction_cases(trajectories, labels)
fig.savefig(FIGURES / "fig7_friction.png", dpi=130)
