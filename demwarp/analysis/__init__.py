"""Measures of beds, craters and projectiles from plain arrays (SI units; no plotting, no files).

Every function takes arrays (positions (N, 3) [m], radii (N,) [m], a trajectory's samples) and, where it needs
one, the scene's container, so it works on a live state, a result file or synthetic data alike. By topic:
:mod:`~demwarp.analysis.bed` (surface height, packing fractions), :mod:`~demwarp.analysis.crater` (height map,
profile, depth, diameter), :mod:`~demwarp.analysis.projectile` (impact measures, stopping times, spin),
:mod:`~demwarp.analysis.temperature` (granular temperature), :mod:`~demwarp.analysis.heap` (the angle of repose),
:mod:`~demwarp.analysis.energy` (Hertz energy) and
:mod:`~demwarp.analysis.correlations` (the literature's laws); every name is also here, as ``analysis.<name>``.
"""

from .bed import (
    bulk_packing_fraction,
    column_tops,
    container_area,
    core_packing_fraction,
    flat_surface_height,
    inside_walls,
)
from .correlations import (
    froude_inverse,
    goldman_time,
    katsuragi_durian_constants,
    katsuragi_durian_depth,
    seguin_depth,
    uehara_crater_diameter,
    uehara_depth,
)
from .crater import (
    bed_crater_diameter,
    bed_crater_profile,
    crater_depth,
    crater_diameter,
    crater_level_diameter,
    crater_profile,
    surface_height_map,
)
from .energy import effective_modulus, hertz_energy
from .heap import angle_of_repose, heap_surface
from .projectile import (
    STOP_FRACTION,
    final_stop_time,
    impact_velocity,
    inertial_deceleration,
    projectile_metrics,
    revolution_angle,
    spin_for_ratio,
    spin_ratio,
    vertical_deceleration,
)
from .temperature import granular_temperature, temperature_field, temperature_slice

__all__ = [
    "STOP_FRACTION", "angle_of_repose", "bed_crater_diameter", "bed_crater_profile", "bulk_packing_fraction", "column_tops", "container_area", "core_packing_fraction",
    "crater_depth", "crater_diameter", "crater_level_diameter", "crater_profile", "effective_modulus", "final_stop_time",
    "flat_surface_height", "froude_inverse", "goldman_time", "granular_temperature", "heap_surface", "hertz_energy", "impact_velocity",
    "inertial_deceleration", "inside_walls", "katsuragi_durian_constants", "katsuragi_durian_depth",
    "projectile_metrics", "revolution_angle", "seguin_depth", "spin_for_ratio", "spin_ratio", "surface_height_map",
    "temperature_field", "temperature_slice", "uehara_crater_diameter", "uehara_depth", "vertical_deceleration",
]
