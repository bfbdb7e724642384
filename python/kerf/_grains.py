"""kerf.grains: a sample of abrasive grains, as `kerf grains` draws it."""
from typing import NamedTuple

from . import _core


class Grains(NamedTuple):
    table: "pandas.DataFrame"  # noqa: F821  one row a grain, the columns of grains.csv
    vertices: list  # per grain, its vertices [um] as an (n, 3) numpy array


def grains(grit="F800", shape="normal", count=1000, seed=1):
    """`kerf grains --grit G --shape S --count N --seed S` without files.

    The table has the columns of grains.csv (id, shape, d_eq_um, volume_um3,
    circumradius_um, faces, vertices, aspect_ratio), unrounded; the vertices are centred
    on each grain's centroid, principal axes along x, y, z. The arguments are checked as
    grains.grit, grains.shape, grains.count and grains.seed are (ValueError).
    """
    import pandas as pd

    columns, vertices = _core.grains(grit, shape, count, seed)
    table = pd.DataFrame(columns)
    table.insert(0, "id", range(len(table)))
    return Grains(table, vertices)
