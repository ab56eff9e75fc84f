"""The scalar observables a solver samples on the host between step blocks."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class Observables:
    """Scalars sampled on the host: kinetic energies [J], contacts (pairs + wall contacts) and max overlap
    δ/min(R) of the last step, max displacement since the last neighbour build [m], rebuilds so far."""

    step: int
    time: float
    kinetic_translational: float
    kinetic_rotational: float
    contacts: int
    max_overlap_ratio: float
    max_displacement: float
    rebuilds: int

    @property
    def kinetic_energy(self) -> float:
        return self.kinetic_translational + self.kinetic_rotational
