"""app/studio/curves/dashed_paths.py: a dashed curve's path, built from its template, is
pyqtgraph's ``arrayToQPath`` path element for element (so the same pixels), for any joins."""

from __future__ import annotations

import numpy as np
import pyqtgraph as pg
import pytest

from app.studio.curves.curve_set import dash_mask
from app.studio.curves.dashed_paths import DashTemplate

pytestmark = pytest.mark.gui


def _elements(path) -> list[tuple[int, float, float]]:  # type: ignore[no-untyped-def]
    return [(int(path.elementAt(i).type.value), path.elementAt(i).x, path.elementAt(i).y)
            for i in range(path.elementCount())]


@pytest.mark.parametrize("joins", ["random", "all", "none", "dashes", "alternate"])
def test_a_templates_path_is_pyqtgraphs_element_for_element(qtbot, joins: str) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(7)
    for n in (0, 1, 2, 3, 5, 17, 200, 1401):
        x = np.sort(rng.random(n)) * 300.0
        connect = {"random": rng.random(n) < 0.5, "all": np.ones(n, dtype=bool),
                   "none": np.zeros(n, dtype=bool), "dashes": dash_mask(n, 300.0, 900.0),
                   "alternate": np.arange(n) % 2 == 0}[joins]
        template = DashTemplate(x, connect)
        for _ in range(2):  # a template serves every curve on its grid
            y = rng.normal(size=n) * 40.0
            expected = pg.arrayToQPath(x, y, connect=connect, finiteCheck=False)
            path = template.path(y)
            assert _elements(path) == _elements(expected), (n, joins)
            assert path == expected
