"""Which row of Table II a run is: a :class:`RowKey` from its resolved config, and from that key
its label (display text only) and its place in the table.

    RowKey.of(config)          # the row of a run's resolved config
    RowKey.mvp(0.2).label      # 'MVP, gamma = 0.2'
    RowKey.mvp(0.2, recovery="push").label
                               # 'MVP, gamma = 0.2 + push'
    RowKey.mvp(0.2, recovery="push", missing_depth=True).label
                               # 'MVP, gamma = 0.2 + push + missing depth'
    RowKey.single_view(perception="oracle", variant=GRID_MAP).label
                               # 'Single viewpoint, grid map, oracle perception'

Code that looks for a row (the shards of one row, the paper's comparisons, the figures' rows)
compares keys, never labels: a label may be reworded without changing which runs are which row.
"""

from __future__ import annotations

from dataclasses import dataclass

#: The policies' order in Table II; a policy not named here comes after them.
_ORDER = {"SingleViewPolicy": 0, "NoExplorationPolicy": 1, "FixedSpiralPolicy": 2, "MVPPolicy": 3}
_PRETTY = {"SingleViewPolicy": "Single viewpoint", "NoExplorationPolicy": "No exploration"}
#: ``RowKey.perception`` of the detectors' classes; any other detector: its class name.
_PERCEPTION = {"GGCNNPredictor": "ggcnn", "OracleGraspPredictor": "oracle"}
#: ``RowKey.variant`` of the single view grasped from the grid map (``variant=single_view_map``).
GRID_MAP = "grid map"


def _class_name(target) -> str:
    return str(target).rsplit(".", 1)[-1]


@dataclass(frozen=True)
class RowKey:
    """A row of Table II: what of a run's resolved config tells its row from the others.

    Frozen and hashable: runs with equal keys are shards of one row, and rows are looked up by key.
    """

    controller: str  #: the policy's class name (``controller._target_``), e.g. ``"MVPPolicy"``
    gamma: float | None = None  #: ``MVPPolicy``'s gamma (None: not given, or not MVP)
    views: int | None = None  #: ``FixedSpiralPolicy``'s ``n_views`` (None: not the fixed spiral)
    variant: str | None = None  #: ``GRID_MAP``: the single view grasped from the grid map
    perception: str = "ggcnn"  #: ``"ggcnn"``, ``"oracle"`` or another detector's class name
    recovery: str = "none"  #: ``experiment.recovery``: ``"push"`` rows are beyond the paper
    missing_depth: bool = False  #: ``experiment.grasp_missing_depth``: beyond the paper too

    @classmethod
    def of(cls, config: dict) -> RowKey:
        """The row of a run's resolved config (its ``controller``, ``map`` and ``perception``)."""
        controller = config.get("controller") or {}
        name = _class_name(controller.get("_target_", "?"))
        detector = _class_name((config.get("perception") or {}).get("_target_", ""))
        perception = _PERCEPTION.get(detector, detector)
        experiment = config.get("experiment") or {}
        beyond = dict(recovery=str(experiment.get("recovery", "none")),
                      missing_depth=bool(experiment.get("grasp_missing_depth", False)))
        if name == "MVPPolicy":
            gamma = float(controller.get("gamma", float("nan")))
            return cls(name, gamma=None if gamma != gamma else gamma, perception=perception, **beyond)
        if name == "FixedSpiralPolicy":
            return cls(name, views=int(controller.get("n_views", 0)), perception=perception, **beyond)
        grid_map = _class_name((config.get("map") or {}).get("_target_", "")) == "GridMap"
        variant = GRID_MAP if name == "SingleViewPolicy" and grid_map else None
        return cls(name, variant=variant, perception=perception, **beyond)

    @classmethod
    def mvp(cls, gamma: float, perception: str = "ggcnn", recovery: str = "none", missing_depth: bool = False
            ) -> RowKey:
        return cls("MVPPolicy", gamma=float(gamma), perception=perception, recovery=recovery,
                   missing_depth=missing_depth)

    @classmethod
    def fixed(cls, views: int, perception: str = "ggcnn") -> RowKey:
        return cls("FixedSpiralPolicy", views=int(views), perception=perception)

    @classmethod
    def single_view(cls, perception: str = "ggcnn", variant: str | None = None, recovery: str = "none",
                    missing_depth: bool = False) -> RowKey:
        return cls("SingleViewPolicy", variant=variant, perception=perception, recovery=recovery,
                   missing_depth=missing_depth)

    @classmethod
    def no_exploration(cls, perception: str = "ggcnn") -> RowKey:
        return cls("NoExplorationPolicy", perception=perception)

    @property
    def is_paper_mvp(self) -> bool:
        """One of the paper's MVP rows: MVP with the detector, without the push (any gamma)."""
        return self == RowKey.mvp(self._gamma) if self.gamma is not None else False

    @property
    def _gamma(self) -> float:
        return float("nan") if self.gamma is None else self.gamma

    @property
    def label(self) -> str:
        """The row's name in the tables and figures, e.g. ``"MVP, gamma = 0.2, oracle perception"``."""
        if self.controller == "SingleViewPolicy" and self.variant == GRID_MAP:
            label = "Single viewpoint, grid map"
        elif self.controller == "MVPPolicy":
            label = f"MVP, gamma = {self._gamma:g}"
        elif self.controller == "FixedSpiralPolicy":
            label = f"Fixed data collection, {self.views or 0} views"
        else:
            label = _PRETTY.get(self.controller, self.controller)
        label = f"{label}, oracle perception" if self.perception == "oracle" else label
        label = label if self.recovery == "none" else f"{label} + {self.recovery}"
        return f"{label} + missing depth" if self.missing_depth else label

    @property
    def sort_key(self) -> tuple:
        """The row's place in Table II: by policy, then gamma / views / variant; oracle rows first."""
        if self.controller == "SingleViewPolicy" and self.variant == GRID_MAP:
            key: tuple = (_ORDER[self.controller], 1)
        elif self.controller == "MVPPolicy":
            key = (_ORDER[self.controller], self._gamma)
        elif self.controller == "FixedSpiralPolicy":
            key = (_ORDER[self.controller], self.views or 0)
        else:
            key = (_ORDER.get(self.controller, 9), 0)
        key = (-1, *key) if self.perception == "oracle" else key
        beyond = self.recovery != "none" or self.missing_depth
        return (9, *key) if beyond else key  # rows beyond the paper come last
