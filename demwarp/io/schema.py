"""The layout of ``result.h5`` (H5MD 1.1), named once for its writer, its reader and the runner.

    /h5md                       version, author (output.author), creator (demwarp and Warp versions, the device),
                                modules/units (H5MD units module: every unit attribute a fixed-length ASCII
                                SI string)
    /particles/<group>/         a bed's grains: box, radius, species (names attribute), id,
        position|velocity|angular_velocity/{value,step,time}    frames in stable-id order
        granular_temperature/{value,step,time}                  θ per grain at each frame [m² s⁻²]
    /observables/<name>/{value,step,time}                       scalar samples (kinetic energies, contacts, ...)
    /observables/projectile/<field>/{value,step,time}           the projectile's samples
    /results                    the run's measures (attributes, SI)
    /parameters                 the resolved scene (attribute scene_yaml)
    /stages/<nn>_<kind>         what each stage did (attributes)

A run has one particle group per bed: ``settled`` (the frames before a trim) and ``grains`` (after it, or the
only one).
"""

#: the particle group of the current bed, and the one the frames before a trim move to
GRAINS = "grains"
SETTLED = "settled"
#: the per-grain time series of a particle group
FRAME_FIELDS = ("position", "velocity", "angular_velocity")
#: the per-grain granular temperature series of a particle group ((frames, N), m² s⁻², the study's Eq. 14)
TEMPERATURE = "granular_temperature"
#: the projectile's sampled fields, in the order of the solver's sample records
PROJECTILE = "projectile"
PROJECTILE_FIELDS = ("position", "velocity", "angular_velocity", "force", "torque")
#: the unit attribute of every series, by name (projectile fields as projectile/<field>)
UNITS = {
    "position": "m", "velocity": "m s-1", "angular_velocity": "rad s-1", "radius": "m", "time": "s", TEMPERATURE: "m2 s-2",
    "kinetic_energy": "J", "kinetic_energy_translational": "J", "kinetic_energy_rotational": "J",
    "max_overlap": "1", "contacts": "1",
    "projectile/position": "m", "projectile/velocity": "m s-1", "projectile/angular_velocity": "rad s-1",
    "projectile/force": "N", "projectile/torque": "N m",
}

#: the unit of every ``/results`` measure (written beside them as the attributes of ``/results/units``)
RESULT_UNITS = {
    "surface_height": "m", "packing_fraction": "1", "packing_fraction_core": "1", "t_contact": "s",
    "penetration_depth": "m", "final_depth": "m", "rebound": "m", "first_stop_time": "s", "final_stop_time": "s",
    "stopping_time": "s", "peak_deceleration": "m s-2", "crater_diameter": "m", "crater_diameter_level": "m", "floor_gap": "m",
    "reached_floor": "1", "angle_of_repose": "degree", "angle_of_repose_sd": "degree", "angle_height_ratio": "degree",
    "heap_height": "m", "heap_radius": "m", "glued_grains": "1",
}
RESULTS = "results"
RESULT_UNITS_GROUP = "results/units"


def particles(group: str, field: str = "") -> str:
    """The path of ``/particles/<group>[/<field>]``."""
    return f"particles/{group}" + (f"/{field}" if field else "")


def projectile(field: str = "") -> str:
    """The path of ``/observables/projectile[/<field>]``."""
    return f"observables/{PROJECTILE}" + (f"/{field}" if field else "")
