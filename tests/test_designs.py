"""famsec_core.designs: axes, seeded space-filling designs, grids, log and integer axes."""

from __future__ import annotations

import numpy as np
import pytest

from famsec_core.designs import Axis, design_points, design_unit
from famsec_core.errors import ParameterError


def test_axis_parse():
    assert Axis.parse("p_trans=0:1") == Axis("task", "p_trans", 0.0, 1.0)
    assert Axis.parse("solver.exploration=10:1000:log") == Axis("solver", "exploration", 10,
                                                                1000, True)
    for bad, msg in [("p_trans", "cannot read axis"), ("p=1:0", "low < high"),
                     ("solver.e=0:10:log", "log axis needs low > 0"),
                     ("p=a:1", "must be numbers")]:
        with pytest.raises(ParameterError, match=msg):
            Axis.parse(bad)


@pytest.mark.parametrize("method", ["sobol", "halton", "lhs", "random"])
def test_designs_are_seeded_and_in_range(method):
    a = design_unit(method, 20, 2, 5)
    assert a.shape == (20, 2) and np.all((a >= 0) & (a <= 1))
    assert np.array_equal(a, design_unit(method, 20, 2, 5))
    assert not np.array_equal(a, design_unit(method, 20, 2, 6))


def test_grid_and_log_and_integer_axes():
    g = design_unit("grid", 3, 2, 0)
    assert g.shape == (9, 2) and sorted(set(g[:, 0])) == [0.0, 0.5, 1.0]
    pts = design_points([Axis("solver", "e", 10, 1000, log=True)], "grid", 3, 0)
    np.testing.assert_allclose(pts[:, 0], [10, 100, 1000])
    ints = design_points([Axis("solver", "d", 1, 10)], "random", 5, 0, integer=[True])
    assert np.all(ints == np.rint(ints))
    with pytest.raises(ParameterError, match="did you mean 'sobol'"):
        design_unit("sobel", 4, 1, 0)
    with pytest.raises(ParameterError, match="at least 2 points per axis"):
        design_unit("grid", 1, 1, 0)
