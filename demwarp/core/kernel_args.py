"""The force kernels' struct arguments (:mod:`demwarp.kernels.types`) over the solver's arrays, assembled once.

A launch passes the grains, the neighbour rows, the springs, the loads and the checks as structs. Each is built
again only when one of its arrays was replaced (a restore, a resume, rows grown or laid out anew), so a launch
costs no struct assembly; the struct held keeps its arrays alive, so an id in its key cannot be a freed array's.
"""

from __future__ import annotations


class KernelArgs:
    """The structs of one solver, by name (``types``: :func:`demwarp.kernels.types.make_types`'s namespace;
    ``scalar``: the solver's ``wp.float32`` or ``wp.float64``)."""

    def __init__(self, types, scalar):
        self.types, self.scalar = types, scalar
        self._held = {}  # name -> (key of its parts, struct)

    def _struct(self, name: str, parts: tuple, build):
        """Struct ``name``, built by ``build()`` when one of ``parts`` (arrays by identity, numbers by value) changed."""
        key = tuple(p if isinstance(p, (int, float)) else id(p) for p in parts)
        held = self._held.get(name)
        if held is None or held[0] != key:
            held = self._held[name] = (key, build())
        return held[1]

    def bodies(self, pj):
        """The projectiles' ``Bodies`` (see :meth:`demwarp.core.projectile.Projectiles.struct`)."""
        return self._struct("bodies", (pj.x, pj.x_lo, pj.v, pj.w, pj.radius, pj.mass, pj.material, pj.count),
                            lambda: pj.struct(self.types))

    def grains(self, st, residual_contacts: bool):
        """The grains' ``Grains`` (the residuals only with residual contacts; else x stands in, unread)."""
        x_lo = st.x_lo if residual_contacts and st.x_lo is not None else st.x

        def build():
            g = self.types.Grains()
            g.x, g.x_lo, g.v, g.w = st.x, x_lo, st.v, st.w
            g.radius, g.mass, g.material = st.radius, st.mass, st.material
            return g
        return self._struct("grains", (st.x, x_lo, st.v, st.w, st.radius, st.mass, st.material), build)

    def rows(self, c):
        """The neighbour rows' ``Rows`` (of :class:`demwarp.core.contacts.Contacts` ``c``)."""
        def build():
            r = self.types.Rows()
            r.index, r.count, r.start, r.slot_stride = c.nbr_index, c.nbr_count, c.nbr_start, int(c.slot_stride)
            return r
        return self._struct("rows", (c.nbr_index, c.nbr_count, c.nbr_start, int(c.slot_stride)), build)

    def _fields(self, name: str, cls, **fields):
        """Struct ``name`` of type ``cls`` with the arrays ``fields`` (its key: their identities)."""
        def build():
            s = cls()
            for field, value in fields.items():
                setattr(s, field, value)
            return s
        return self._struct(name, tuple(fields.values()), build)

    def springs(self, name: str, spring_t, spring_r):
        """The ``Springs`` struct ``name`` over ξ [m] and M_hist [N m] by slot."""
        return self._fields(name, self.types.Springs, t=spring_t, r=spring_r)

    def loads(self, name: str, f, t):
        """The ``Loads`` struct ``name`` over force [N] and torque [N m]."""
        return self._fields(name, self.types.Loads, f=f, t=t)

    def checks(self, measure: bool, max_overlap, contact_count, error, limit: float):
        """The ``Checks`` of a step that measures or not, the overlap limit δ/min(R_i, R_j) ``limit``."""
        def build():
            c = self.types.Checks()
            c.measure, c.overlap_limit = int(measure), self.scalar(limit)
            c.max_overlap_ratio, c.contact_count, c.error = max_overlap, contact_count, error
            return c
        return self._struct(f"checks_{int(measure)}", (max_overlap, contact_count, error, float(limit)), build)
