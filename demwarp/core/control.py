"""What the stages may change between step blocks (Newton's ``Control``): the friction of every material pair.

The settle replaces μ and μ_r of every pair to set the packing fraction (the study's method) and gives them back
afterwards. The kernels read the pair tables the solver hands them; :class:`Control` holds the scene's tables and
the ones in force.
"""

from __future__ import annotations

import numpy as np


class Control:
    """The friction tables in force.

    Attributes:
        friction, rolling_friction: the overrides in force (None: the scene's own).
        mu, mu_r: the device tables in force, flattened [M²].
    """

    def __init__(self, model, table):
        """``table(array)`` puts a (M, M) float64 table on the device in the solver's scalar."""
        self._model = model
        self._table = table
        self._scene = (table(model.pair_mu), table(model.pair_mu_r))
        self.mu, self.mu_r = self._scene
        self.friction = self.rolling_friction = None

    def override_friction(self, friction=None, rolling_friction=None):
        """Replace μ and/or μ_r of every material pair (None keeps the scene's); :meth:`restore_friction` undoes it."""
        m = self._model
        self.friction, self.rolling_friction = friction, rolling_friction
        if friction is None and rolling_friction is None:
            self.mu, self.mu_r = self._scene
            return
        mu = m.pair_mu if friction is None else np.full_like(m.pair_mu, friction)
        mu_r = m.pair_mu_r if rolling_friction is None else np.full_like(m.pair_mu_r, rolling_friction)
        self.mu, self.mu_r = self._table(mu), self._table(mu_r)

    def restore_friction(self):
        """Back to the scene's μ and μ_r."""
        self.override_friction(None, None)

    @property
    def overrides(self) -> tuple:
        """(friction, rolling_friction) in force (None: the scene's), to carry over to a new solver."""
        return self.friction, self.rolling_friction
