"""Which of the map's cells the pick loop checks for an executable grasp (``ExperimentSettings.candidates_of``)."""

from __future__ import annotations

import numpy as np
import pytest

from mvp_tasks.experiment.settings import ExperimentSettings
from mvp_tasks.interfaces import Grasp


class Map:
    """Cells of the given qualities, best first, as ``GridMap.grasp_candidates`` yields them."""

    def __init__(self, qualities):
        self.qualities, self.made = qualities, 0

    def grasp_candidates(self, limit):
        for q in self.qualities[:limit]:
            self.made += 1
            yield Grasp(np.zeros(3), 0.0, 0.03, quality=q)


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
