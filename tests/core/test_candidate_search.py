"""Which of the map's cells the pick loop checks for an executable grasp (``ExperimentSettings.candidates_of``)."""

from __future__ import annotations

import numpy as np
import pytest

from mvp_tasks.datatypes import HeightField
from mvp_tasks.experiment.settings import ExperimentSettings
from mvp_tasks.interfaces import Grasp


class Map:
    """Cells of the given qualities (and surface points, default: on a 3 cm object at the bin's
    centre), best first, as ``GridMap.grasp_candidates`` yields them."""

    def __init__(self, qualities, points=None):
        self.qualities, self.made = qualities, 0
        self.points = [(0.0, 0.0, 0.03)] * len(qualities) if points is None else points

    def grasp_candidates(self, limit):
        for q, p in zip(self.qualities[:limit], self.points):
            self.made += 1
            yield Grasp(np.array(p, dtype=float), 0.0, 0.03, quality=q)


def _qualities(settings: ExperimentSettings, qualities) -> list[float]:
    return [g.quality for g in settings.candidates_of(Map(qualities))]


def test_the_search_stops_where_the_detector_no_longer_calls_a_cell_a_grasp():
    settings = ExperimentSettings(min_candidate_quality=0.2)  # GG-CNN's peak threshold
    assert _qualities(settings, [0.9, 0.5, 0.2, 0.19, 0.05]) == [0.9, 0.5, 0.2]
    assert ExperimentSettings().min_candidate_quality == 0.0  # the default checks every cell
    assert _qualities(ExperimentSettings(), [0.9, 0.05, 0.0]) == [0.9, 0.05, 0.0]
    assert _qualities(ExperimentSettings(grasp_candidates=2), [0.9, 0.5, 0.3]) == [0.9, 0.5]


def test_the_best_cell_is_always_checked_and_an_empty_map_gives_none():
    assert _qualities(ExperimentSettings(min_candidate_quality=0.2), [0.1, 0.05]) == [0.1]
    assert _qualities(ExperimentSettings(), []) == []


def test_cells_under_the_threshold_are_never_made():
    cells = Map([0.9, 0.1] + [0.05] * 100)
    assert len(list(ExperimentSettings(min_candidate_quality=0.2).candidates_of(cells))) == 1 and cells.made == 2


def test_a_bad_threshold_is_named():
    with pytest.raises(ValueError, match=r"experiment.min_candidate_quality must be a number in \[0, 1\], got 1.5"):
        ExperimentSettings(min_candidate_quality=1.5)


def test_cells_on_the_bare_floor_or_a_wall_top_are_never_checked():
    """A 30 cm bin with 5 cm walls: a surface within 5 mm of the floor inside it, or of the wall's
    top over a wall or beyond, holds nothing to grasp, the best cell included; what lies on the
    floor or overhangs a wall does."""
    field = HeightField(bin_half_m=0.15, wall_top_m=0.05)
    points = [(0.0, 0.0, 0.004), (0.152, 0.0, 0.052), (0.0, -0.165, 0.0), (0.149, 0.0, 0.051),
              (0.0, 0.0, 0.013), (0.152, 0.0, 0.057)]
    cells = Map([0.9, 0.8, 0.7, 0.6, 0.5, 0.4], points)
    kept = list(ExperimentSettings().candidates_of(cells, field))
    assert [g.quality for g in kept] == [0.6, 0.5, 0.4]
    assert [g.quality for g in ExperimentSettings(skip_bare_cells=False).candidates_of(Map(cells.qualities, points),
                                                                                           field)] == cells.qualities
    assert len(list(ExperimentSettings().candidates_of(Map([0.9], points[:1]), field))) == 0
    np.testing.assert_array_equal(field.is_bare(np.array(points)), [True, True, True, False, False, False])
