"""How the objects that ended out of both bins left them: each route, traced through ``moved``."""

from __future__ import annotations

import pytest

from mvp_tasks.experiment.losses import ROUTES, Route, pile_losses, route_of


def _attempt(n: int, reason: str, moved: dict, held: str | None = None, phase: str | None = "release") -> dict:
    return {"attempt": n, "reason": reason, "held_object": held, "phase": phase,
            "moved": {name: list(fates) for name, fates in moved.items()}}


@pytest.mark.parametrize(("name", "before", "record", "route"), [
    ("a", "delivered", _attempt(0, "success", {}, held="b"), Route.OUT_OF_THE_DROP_BIN),
    ("a", "in_bin", _attempt(0, "pushed", {}, phase=None), Route.PUSHED),
    ("a", "in_bin", _attempt(0, "stuck", {}, held="a"), Route.STUCK),
    ("a", "in_bin", _attempt(0, "dropped", {}, held="a", phase="transport"), Route.DROPPED),
    ("a", "in_bin", _attempt(0, "success", {}, held="b", phase="release"), Route.CARRIED),
    ("a", "in_bin", _attempt(0, "missed", {}, phase="close"), Route.KNOCKED),
    ("a", "in_bin", _attempt(0, "collision", {}, phase="descent"), Route.KNOCKED),
])
def test_each_route_from_the_attempt_that_took_the_object_out(name, before, record, route):
    assert route_of(name, before, record) == route


def test_a_pile_traces_each_lost_object_to_the_attempt_that_took_it_out_of_a_bin():
    pile = {"fates": {"bowl": "floor", "ring": "on_robot", "box": "delivered", "cup": "floor", "mug": "in_bin",
                      "cone": "floor"}}
    records = [
        _attempt(0, "stuck", {"bowl": ("in_bin", "on_robot")}, held="bowl"),        # hangs on a finger ...
        _attempt(1, "success", {"bowl": ("on_robot", "floor"), "box": ("in_bin", "delivered"),  # ... falls off
                                "cup": ("in_bin", "delivered")}, held="box"),
        _attempt(2, "success", {"cup": ("delivered", "floor"), "ring": ("in_bin", "on_robot")}, held="lid"),
    ]
    losses = pile_losses(pile, records)
    assert losses == {
        "bowl": {"fate": "floor", "route": "stuck", "attempt": 0, "via_robot": True},
        "ring": {"fate": "on_robot", "route": "carried", "attempt": 2, "via_robot": True},
        "cup": {"fate": "floor", "route": "out_of_the_drop_bin", "attempt": 2, "via_robot": False},
        "cone": {"fate": "floor", "route": "untraced", "attempt": None, "via_robot": False},
    }
    assert set(ROUTES) >= {loss["route"] for loss in losses.values()}


def test_records_before_moves_existed_give_no_trace():
    pile = {"fates": {"bowl": "floor"}}
    assert pile_losses(pile, [{"attempt": 0, "reason": "success"}]) is None
    assert pile_losses({"objects_left": 1}, []) is None
