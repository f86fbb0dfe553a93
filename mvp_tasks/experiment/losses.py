"""How the objects that ended a pile out of both bins left them, traced through the attempts'
``moved`` records (``fates.fate_moves``): for each such object, the last attempt that took it
out of a bin, and in what way; and whether it hung on the robot on its way to where it ended."""

from __future__ import annotations

from enum import StrEnum

from mvp_tasks.experiment.records import PUSHED
from mvp_tasks.fates import OUT_OF_BOTH, Fate


class Route(StrEnum):
    """How an object left the bins, the first that applies in this order."""

    #: it had been delivered: a later attempt (or its own bounce) took it out of the drop bin
    OUT_OF_THE_DROP_BIN = "out_of_the_drop_bin"
    #: a push moved it out of the pick bin
    PUSHED = "pushed"
    #: the hand's own object, left on the fingers after they opened over the drop bin
    STUCK = "stuck"
    #: the hand's own object, lost in the lift, the transport or the release (or dragged out after it)
    DROPPED = "dropped"
    #: another object, lifted with the hand's and lost on the way
    CARRIED = "carried"
    #: another object, knocked out by the approach, the descent or the close
    KNOCKED = "knocked"
    #: out of both bins before the pile's first attempt: no attempt moved it out
    UNTRACED = "untraced"


ROUTES = tuple(route.value for route in Route)
#: The phases of a grasp after the fingers closed: an object leaving the bin then went with the hand.
CARRYING_PHASES = ("lift", "transport", "release")
_BINS = (Fate.IN_BIN, Fate.DELIVERED)


def route_of(name: str, before: str, record: dict) -> Route:
    """How the attempt ``record`` took object ``name`` out of a bin it was in (``before``)."""
    if before == Fate.DELIVERED:
        return Route.OUT_OF_THE_DROP_BIN
    if record["reason"] == PUSHED:
        return Route.PUSHED
    if name == record.get("held_object"):
        return Route.STUCK if record["reason"] == "stuck" else Route.DROPPED
    return Route.CARRIED if record.get("phase") in CARRYING_PHASES else Route.KNOCKED


def pile_losses(pile: dict, records: list[dict]) -> dict[str, dict] | None:
    """Each object the pile ended with out of both bins, by name: where it ended (``fate``), how it
    left the bins (``route``, ``Route``), in which attempt, and whether it was on the robot after
    (``via_robot``). ``records``: the pile's attempts in order. None when the records predate
    ``moved`` or the pile its ``fates``."""
    if "fates" not in pile or any("moved" not in r for r in records):
        return None
    losses = {}
    for name, fate in pile["fates"].items():
        if fate not in OUT_OF_BOTH:
            continue
        left, via_robot = None, False
        for record in records:
            move = record["moved"].get(name)
            if move is None:
                continue
            before, after = move
            if before in _BINS and after not in _BINS:
                left, via_robot = (record, before), after == Fate.ON_ROBOT
            elif after == Fate.ON_ROBOT:
                via_robot = True
        if left is None:
            losses[name] = {"fate": fate, "route": str(Route.UNTRACED), "attempt": None, "via_robot": via_robot}
            continue
        record, before = left
        losses[name] = {"fate": fate, "route": str(route_of(name, before, record)), "attempt": record["attempt"],
                        "via_robot": via_robot}
    return losses
