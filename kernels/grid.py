"""The neighbour search's kernels in one namespace: linked cells and list building (:mod:`.cells`), history
remapping (:mod:`.history`) and reordering (:mod:`.reorder`)."""

from .cells import make_cell_kernels
from .history import make_history_kernels
from .reorder import make_gather, make_reorder_kernels
from .types import Namespace

__all__ = ["make_gather", "make_grid_kernels"]

_kernels = {}


def make_grid_kernels(scalar):
    """Return every kernel :class:`demwarp.core.contacts.Contacts` launches, for one scalar type, as one namespace."""
    if scalar not in _kernels:
        cells, history, reorder = make_cell_kernels(scalar), make_history_kernels(scalar), make_reorder_kernels(scalar)
        _kernels[scalar] = Namespace(
            clear_cells=cells.clear_cells, link_cells=cells.link_cells, fill_neighbors=cells.fill_neighbors,
            finish_build=cells.finish_build,
            remap_history=history.remap_history, cell_keys=reorder.cell_keys,
            invert_permutation=reorder.invert_permutation,
        )
    return _kernels[scalar]
