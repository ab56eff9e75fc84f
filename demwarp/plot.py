"""The study's figure types in matplotlib (Carvalho, Lima & Franklin 2023, Figs. 2-10).

Every function draws precomputed numbers — the measures come from :mod:`demwarp.analysis` and
:mod:`demwarp.results` — and returns the matplotlib ``Figure``. A *table* is a dict of equal-length
arrays or a list of row dicts (one row per run: the sweep table or the runs' ``/results`` plus the
overrides), in SI units; the axes show mm, ms and g as the study does.

    from demwarp import plot
    fig = plot.morphology(table, grain_density=2600, projectile_density=7865, projectile_diameter=0.015)
    fig.savefig("fig2.png", dpi=150)
"""

from __future__ import annotations

import numpy as np

from . import analysis

#: the study's representative friction coefficient μ_rep used in its correlations (Eqs. 7-8)
MU_REP = 0.52


def _figure(ncols=1, nrows=1, width=4.2, height=3.4):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(nrows, ncols, figsize=(width * ncols, height * nrows), squeeze=False,
                             constrained_layout=True)
    return fig, axes.ravel()


def as_columns(table) -> dict:
    """A table (dict of arrays or list of row dicts) as a dict of float arrays."""
    if isinstance(table, dict):
        return {k: np.asarray(v) for k, v in table.items()}
    keys = sorted({k for row in table for k in row})
    return {k: np.asarray([row.get(k, np.nan) for row in table]) for k in keys}


def _groups(cols, key, digits=3):
    """(label value, mask) per distinct rounded value of column ``key`` (one group if absent)."""
    if key not in cols:
        return [(None, np.ones(len(next(iter(cols.values()))), dtype=bool))]
    values = np.round(cols[key].astype(float), digits)
    return [(v, values == v) for v in np.unique(values[np.isfinite(values)])]


def realisation_means(x, y, cases):
    """The points of one series with their realisations pooled: the rows that share a case (``cases``: one
    hashable per row, e.g. its drop height; the off-axis repeats of an impact share it) become one point at the
    mean of ``x`` and ``y``, with the lowest and highest ``y`` as its bar. Returns (x, y, y − lowest, highest − y,
    count) as arrays in the cases' sorted order; rows with a non-finite ``x`` or ``y`` are left out."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    keep = np.isfinite(x) & np.isfinite(y)
    keys = [c for c, k in zip(cases, keep) if k]
    x, y = x[keep], y[keep]
    out = []
    for c in sorted(set(keys)):
        m = np.array([k == c for k in keys])
        out.append((x[m].mean(), y[m].mean(), y[m].mean() - y[m].min(), y[m].max() - y[m].mean(), m.sum()))
    return tuple(np.array(v) for v in zip(*out)) if out else tuple(np.zeros(0) for _ in range(5))


def _pooled(ax, x, y, cases, *, fmt="o", label=None):
    """Draw one series with :func:`realisation_means`: a marker per case and, where a case has several
    realisations, a bar over their range."""
    mx, my, lo, hi, _n = realisation_means(x, y, cases)
    ax.errorbar(mx, my, yerr=[lo, hi], fmt=fmt, label=label)


def total_drop_height(cols) -> np.ndarray:
    """H = h + δ [m], the total distance the projectile falls (the study's abscissa in Figs. 2-3)."""
    return cols["drop_height"] + cols["penetration_depth"]


def morphology(table, *, grain_density, projectile_density, projectile_diameter, mu_rep=MU_REP,
               group_by="packing_fraction", gravity=9.81):
    """Fig. 2: crater diameter D_c (a) and penetration depth δ (b) against H = h + δ, and δ against the impact
    speed V_p = √(2 g h) (c), one series per value of ``group_by`` (the packing fraction, or a column naming each
    run's bed), the runs at one drop height pooled (:func:`realisation_means`: the mean, and the realisations'
    range as a bar), with the correlations of Uehara et al. (Eqs. 7-8) and, for δ, of Seguin et al. (Eq. 11)."""
    cols = as_columns(table)
    fig, (a, b, c) = _figure(3)
    big_h = total_drop_height(cols)
    v_p = np.sqrt(2 * gravity * cols["drop_height"])
    h_line = np.linspace(np.nanmin(big_h) * 0.9, np.nanmax(big_h) * 1.1, 50) if np.isfinite(big_h).any() else None
    for phi, m in _groups(cols, group_by):
        label = None if phi is None else f"φ = {phi:.3f}"
        heights = list(cols["drop_height"][m])
        _pooled(a, big_h[m] * 1e3, cols["crater_diameter"][m] * 1e3, heights, label=label)
        _pooled(b, big_h[m] * 1e3, cols["penetration_depth"][m] * 1e3, heights, label=label)
        _pooled(c, v_p[m], cols["penetration_depth"][m] * 1e3, heights, fmt="o-", label=label)
    if h_line is not None:
        a.plot(h_line * 1e3, analysis.uehara_crater_diameter(projectile_density, grain_density, mu_rep,
                                                             projectile_diameter, h_line) * 1e3, "k--",
               label="Uehara et al. (7)")
        b.plot(h_line * 1e3, analysis.uehara_depth(projectile_density, grain_density, mu_rep, projectile_diameter,
                                                   h_line) * 1e3, "k--", label="Uehara et al. (8)")
        b.plot(h_line * 1e3, analysis.seguin_depth(projectile_density, grain_density, projectile_diameter, h_line)
               * 1e3, "k:", label="Seguin et al. (11)")
    a.set(xlabel="H = h + δ (mm)", ylabel="$D_c$ (mm)", title="(a) crater diameter")
    b.set(xlabel="H = h + δ (mm)", ylabel="δ (mm)", title="(b) penetration depth")
    c.set(xlabel="$V_p$ (m/s)", ylabel="δ (mm)", title="(c) depth against impact speed")
    for ax in (a, b, c):
        ax.legend(fontsize="small")
    return fig


def depth_collapse(table, *, exponent=4.5, group_by="packing_fraction"):
    """Fig. 3: δ φ^{9/2} against H = h + δ (each run's own φ): the packing fractions collapse on one curve; one
    series per value of ``group_by``, the runs at one drop height pooled (:func:`realisation_means`)."""
    cols = as_columns(table)
    fig, (ax,) = _figure()
    big_h = total_drop_height(cols)
    for phi, m in _groups(cols, group_by):
        _pooled(ax, big_h[m] * 1e3, cols["penetration_depth"][m] * cols["packing_fraction"][m] ** exponent * 1e3,
                list(cols["drop_height"][m]), label=None if phi is None else f"φ = {phi:.3f}")
    ax.set(xlabel="H = h + δ (mm)", ylabel=r"δ φ$^{9/2}$ (mm)", title="penetration depth collapse")
    ax.legend(fontsize="small")
    return fig


def deceleration(trajectories, labels, *, gravity=9.81, drop_heights=None, peaks=None, peak_groups=None):
    """Fig. 4: a_y/g against t for each run (a) and, when ``drop_heights`` [m] and ``peaks`` [m/s²] are given (one
    per run, any runs), the peak deceleration against V_p² = 2 g h (b), one series per label of ``peak_groups``
    (e.g. each run's packing fraction; one series if None), the runs at one height pooled
    (:func:`realisation_means`), each series with its linear fit through the origin."""
    panels = 2 if drop_heights is not None and peaks is not None else 1
    fig, axes = _figure(panels)
    for tr, label in zip(trajectories, labels):
        axes[0].plot(tr.time * 1e3, tr.deceleration / gravity, label=label)
    axes[0].set(xlabel="t (ms)", ylabel="$a_y$/g", title="(a) deceleration")
    axes[0].legend(fontsize="small")
    if panels == 2:
        heights = np.asarray(drop_heights, dtype=float)
        v2_all, p_all = 2 * gravity * heights, np.asarray(peaks, dtype=float)
        groups = list(peak_groups) if peak_groups is not None else [None] * len(heights)
        for group in sorted(set(groups), key=str):
            m = np.array([g == group for g in groups])
            v2, p = v2_all[m], p_all[m]
            _pooled(axes[1], v2, p / gravity, list(heights[m]), label=group)
            ok = np.isfinite(p)
            if len(set(v2[ok])) >= 2:
                slope = float(np.sum(v2[ok] * p[ok]) / np.sum(v2[ok] ** 2))
                line = np.linspace(0, v2.max() * 1.05, 20)
                axes[1].plot(line, slope * line / gravity, "--", color="0.3",
                             label=f"{slope:.3g} m⁻¹ × $V_p^2$" + (f" ({group})" if group else ""))
        axes[1].legend(fontsize="small")
        axes[1].set(xlabel="$V_p^2$ (m²/s²)", ylabel="peak $a_y$/g", title="(b) peak deceleration")
    return fig


def velocity(trajectories, labels, *, zoom_after=None, stops=None, t_o=None, gravity=9.81):
    """Fig. 5: V_y(t) for each run (a), with an inset zoomed on the rebound (V_y > 0 after the first stop), from
    ``zoom_after`` [s] (default: the earliest first stop of the runs); with ``stops`` (a table of any runs with
    ``drop_height`` and ``final_stop_time``), the stopping time t_c against V_p = √(2 g h) (b), the runs at one
    height pooled (:func:`realisation_means`), and the time scale ``t_o`` [s] as a line."""
    fig, axes = _figure(2 if stops is not None else 1)
    ax = axes[0]
    first_stops = []
    for tr, label in zip(trajectories, labels):
        ax.plot(tr.time * 1e3, tr.velocity_y, label=label)
        up = np.nonzero(tr.velocity_y >= 0)[0]
        if up.size:
            first_stops.append(tr.time[up[0]])
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set(xlabel="t (ms)", ylabel="$V_y$ (m/s)", title="(a) projectile velocity" if stops is not None else
           "projectile velocity")
    ax.legend(fontsize="small", loc="lower right")
    t0 = zoom_after if zoom_after is not None else (min(first_stops) if first_stops else None)
    if t0 is not None:
        inset = ax.inset_axes([0.45, 0.45, 0.5, 0.4])
        top = 0.0
        for tr in trajectories:
            m = tr.time >= t0
            inset.plot(tr.time[m] * 1e3, tr.velocity_y[m])
            if m.any():
                top = max(top, float(np.max(tr.velocity_y[m])))
        inset.axhline(0.0, color="0.6", lw=0.8)
        inset.set_ylim(-max(top, 1e-4), max(top, 1e-4) * 1.2)
        inset.set_title("rebound", fontsize="small")
        inset.tick_params(labelsize="x-small")
    if stops is not None:
        cols = as_columns(stops)
        h = cols["drop_height"].astype(float)
        _pooled(axes[1], np.sqrt(2 * gravity * h), cols["final_stop_time"].astype(float) * 1e3, list(h))
        if t_o is not None:
            axes[1].axhline(t_o * 1e3, color="k", ls="--", label=f"$t_o$ = {t_o * 1e3:.1f} ms")
            axes[1].legend(fontsize="small")
        axes[1].set(xlabel="$V_p$ (m/s)", ylabel="$t_c$ (ms)", title="(b) stopping time", ylim=(0, None))
    return fig


def temperature_snapshots(slices, times, trajectory=None, *, gravity=9.81, vmin=1e-8, vmax=None):
    """Fig. 6: θ on a vertical slice at several times (``slices``: (h centres, z centres, θ) of
    :func:`demwarp.analysis.temperature_slice`), log colour scale, and (with ``trajectory``) a_y/g(t) marked at
    those times."""
    from matplotlib.colors import LogNorm

    n = len(slices)
    fig, axes = _figure(n + (1 if trajectory is not None else 0), width=3.2, height=3.0)
    finite = [s[2][np.isfinite(s[2]) & (s[2] > 0)] for s in slices]
    top = vmax or max((float(f.max()) for f in finite if f.size), default=1.0)
    norm = LogNorm(vmin=vmin, vmax=max(top, vmin * 10))
    image = None
    for ax, (h, z, theta), t in zip(axes, slices, times):
        image = ax.pcolormesh(h * 1e3, z * 1e3, np.where(theta > 0, theta, np.nan), norm=norm, cmap="inferno",
                              shading="nearest")
        ax.set(xlabel="x (mm)", ylabel="z (mm)", title=f"t = {t * 1e3:.1f} ms", aspect="equal")
    if image is not None:
        fig.colorbar(image, ax=list(axes[:n]), label="θ (m²/s²)", shrink=0.8)
    if trajectory is not None:
        ax = axes[n]
        ax.plot(trajectory.time * 1e3, trajectory.deceleration / gravity)
        for t in times:
            ax.axvline(t * 1e3, color="0.5", ls=":")
        ax.set(xlabel="t (ms)", ylabel="$a_y$/g", title="deceleration")
    return fig


def friction_cases(trajectories, labels):
    """Fig. 7: the projectile's depth y(t) (a) and V_y(t) (b) for the friction cases (frictionless, partly
    frictionless, frictional), one curve each."""
    fig, (a, b) = _figure(2)
    for tr, label in zip(trajectories, labels):
        a.plot(tr.time * 1e3, tr.depth * 1e3, label=label)
        b.plot(tr.time * 1e3, tr.velocity_y, label=label)
    a.set(xlabel="t (ms)", ylabel="y (mm)", title="(a) depth")
    a.invert_yaxis()
    b.set(xlabel="t (ms)", ylabel="$V_y$ (m/s)", title="(b) velocity")
    a.legend(fontsize="small")
    return fig


def spin(table, *, axis_key="spin_axis_label"):
    """Figs. 8 and 10: crater diameter D_c (a, where the table has it), penetration depth δ (b) and total
    revolution angle α (c) against K_ω/K_v, one series per spin axis (column ``axis_key``, e.g.
    "vertical"/"horizontal"; one series if absent), the runs at one ratio pooled (:func:`realisation_means`)."""
    cols = as_columns(table)
    measures = [("crater_diameter", 1e3, "$D_c$ (mm)", "crater diameter")] if "crater_diameter" in cols else []
    measures += [("penetration_depth", 1e3, "δ (mm)", "penetration depth"), ("revolution_angle", 1.0, "α (°)",
                                                                               "revolution angle")]
    fig, axes = _figure(len(measures))
    labels = [None]
    if axis_key in cols:
        labels = sorted({str(v) for v in cols[axis_key]})
    for lab in labels:
        m = np.ones(len(cols["spin_ratio"]), dtype=bool) if lab is None else np.array(
            [str(v) == lab for v in cols[axis_key]])
        ratios = cols["spin_ratio"][m].astype(float)
        for ax, (key, scale, _, _) in zip(axes, measures):
            if key in cols:
                _pooled(ax, ratios, cols[key][m].astype(float) * scale, list(np.round(ratios, 6)), fmt="o-", label=lab)
    for i, (ax, (_, _, ylabel, title)) in enumerate(zip(axes, measures)):
        ax.set(xlabel=r"$K_\omega/K_v$", ylabel=ylabel, title=f"({'abc'[i]}) {title}")
    if labels != [None]:
        axes[0].legend(fontsize="small")
    return fig


def crater_top_view(x_centres, y_centres, heights, *, surface_height=None):
    """Fig. 9: the crater seen from above, coloured by the surface height (relative to ``surface_height``
    when given) [mm]; ``heights`` from :func:`demwarp.analysis.surface_height_map`."""
    fig, (ax,) = _figure(width=4.6, height=4.0)
    z = heights - (surface_height if surface_height is not None else 0.0)
    image = ax.pcolormesh(np.asarray(x_centres) * 1e3, np.asarray(y_centres) * 1e3, z * 1e3, cmap="viridis",
                          shading="nearest")
    fig.colorbar(image, ax=ax, label="surface height" + (" − $z_s$" if surface_height is not None else "") + " (mm)")
    ax.set(xlabel="x (mm)", ylabel="y (mm)", aspect="equal", title="crater, top view")
    return fig


def heap(position, radius, *, cell, measures=None, low=0.2, high=0.8):
    """The heap's free surface against the distance from its axis (the column tops of
    :func:`demwarp.analysis.heap_surface`, on the floor), the flank band between ``low`` and ``high`` of its height,
    and, with ``measures`` (:func:`demwarp.analysis.angle_of_repose`'s dict, or a run's ``/results``), the angle of
    repose as a line down from the apex [mm]."""
    from .config.scene import Container

    rho, _theta, top = analysis.heap_surface(position, radius, Container(shape="floor", material="-"), cell)
    fig, (ax,) = _figure(width=5.0, height=3.2)
    height = float(top.max())
    ax.axhspan(low * height * 1e3, high * height * 1e3, color="0.92", label="the flank fitted")
    ax.plot(rho * 1e3, top * 1e3, ".", ms=3, color="tab:brown", label="column tops")
    title = "heap"
    if measures:
        angle, sd = measures["angle_of_repose"], measures.get("angle_of_repose_sd", float("nan"))
        r = np.linspace(0.0, height / np.tan(np.radians(angle)), 50)
        ax.plot(r * 1e3, (height - r * np.tan(np.radians(angle))) * 1e3, "k--",
                label=f"{angle:.1f}° from the apex")
        title = f"angle of repose {angle:.1f} ± {sd:.1f}°"
    ax.set(xlabel="distance from the axis (mm)", ylabel="surface height (mm)", title=title, ylim=(0, None))
    ax.legend(fontsize="small")
    return fig
