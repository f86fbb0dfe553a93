"""The data types and plugin protocols shared by perception, mapping, planning and the arm.

Pure Python / numpy: nothing here imports sapien or mani_skill, so a real robot can reuse
every consumer of these types.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:  # the arm's result types; annotations only, so no import cycle
    from mvp_tasks.arm.clearance import ExecutableChoice, HeightField
    from mvp_tasks.arm.outcome import FollowResult, GraspOutcome

#: The Panda hand's maximum opening between the fingers, metres.
PANDA_MAX_OPENING_M = 0.08


@dataclass(frozen=True)
class GraspMaps:
    """Pixelwise grasp predictions over one depth image; all arrays (H, W) float32.

    ``quality`` in [0, 1]; ``angle_rad`` is the grasp rotation about the camera axis in the
    image plane, wrapped to [0, pi); ``width_px`` is the opening in image pixels.
    """

    quality: np.ndarray
    angle_rad: np.ndarray
    width_px: np.ndarray

    def __post_init__(self) -> None:
        shapes = {a.shape for a in (self.quality, self.angle_rad, self.width_px)}
        if len(shapes) != 1 or len(next(iter(shapes))) != 2:
            raise ValueError(f"GraspMaps: quality, angle_rad and width_px must share one (H, W) shape, got {shapes}")


@dataclass(frozen=True)
class Grasp:
    """A top-down parallel-jaw grasp in the world frame (z up).

    ``center_xyz``: the point between the fingertips at the grasp depth, metres;
    ``angle_rad``: rotation of the finger axis about world z, [0, pi);
    ``width_m``: the opening the detector asked for; ``quality`` in [0, 1];
    ``entropy``: the grid cell's quality entropy (nats) when it came from a grid map.
    """

    center_xyz: np.ndarray
    angle_rad: float
    width_m: float
    quality: float
    entropy: float = float("nan")

    def __post_init__(self) -> None:
        c = np.asarray(self.center_xyz, dtype=np.float64).reshape(-1)
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise ValueError(f"Grasp.center_xyz must be 3 finite numbers, got {self.center_xyz!r}")
        object.__setattr__(self, "center_xyz", c)
        if not np.isfinite(self.angle_rad):
            raise ValueError(f"Grasp.angle_rad must be finite, got {self.angle_rad!r}")
        object.__setattr__(self, "angle_rad", float(np.mod(self.angle_rad, np.pi)))
        if not (np.isfinite(self.width_m) and self.width_m >= 0.0):
            raise ValueError(f"Grasp.width_m must be a finite number >= 0, got {self.width_m!r}")


@runtime_checkable
class GraspPredictor(Protocol):
    """A pixelwise grasp detector (GG-CNN or a user's own)."""

    def predict(self, depth_m: np.ndarray, K: np.ndarray) -> GraspMaps:
        """Grasp maps for ``depth_m`` (metres, NaN where invalid): either ``GraspMaps`` the size
        of ``depth_m``, or a ``perception.ggcnn.GraspPrediction`` on the detector's own crop grid
        (its ``crop``, ``depth_m`` and ``valid``), as GG-CNN and the oracle give;
        ``experiment.observation.to_world`` takes both."""
        ...


@runtime_checkable
class ViewpointPolicy(Protocol):
    """Chooses where the wrist camera goes next while the arm reaches down.

    The pick loop calls ``reset(start_xyz)`` once per attempt, then at every control step
    (10 Hz): ``wants_observation(camera_xyz)`` (if True it renders a frame, predicts and adds it
    to the grasp map) and ``command(grid, camera_xyz)``; it stops reaching when ``command``
    returns None and executes the first of ``grid.grasp_candidates(...)`` the hand can execute. Positions are camera positions in the world
    frame (z up, metres above the bin floor).
    """

    def reset(self, start_xyz: np.ndarray) -> None:
        """Start an attempt from ``start_xyz`` (forget the previous one)."""
        ...

    def wants_observation(self, camera_xyz: np.ndarray) -> bool:
        """Whether to take a view from ``camera_xyz`` at this control step."""
        ...

    def command(self, grid, camera_xyz: np.ndarray) -> np.ndarray | None:
        """Unit velocity (3,) in the world frame (|v| = 1), or None when the reach is over."""
        ...

    @property
    def viewpoints(self) -> int:
        """How many times ``wants_observation`` returned True since ``reset``."""
        ...


@runtime_checkable
class GraspMap(Protocol):
    """Where the pick loop keeps a reach's observations and gets its grasps from: the grid map
    (``mapping.grid_map.GridMap``) or the single-view baseline's best pixels
    (``mapping.single_frame.SingleFrameGrasps``). ``spec`` is a ``mapping.grid_map.GridSpec``."""

    spec: object
    edge_cells: int

    def reset(self, keep_failures: bool = True) -> None:
        """Forget the observations (a new attempt); the failures too unless ``keep_failures``."""
        ...

    def add_observation(self, points_xyz: np.ndarray, quality: np.ndarray, angle_rad: np.ndarray,
                        width_m: np.ndarray) -> int:
        """Add one frame's world points (N, 3) and their grasps; returns how many were ignored."""
        ...

    def add_failure(self, xy) -> None:
        """A grasp at world ``xy`` failed."""
        ...

    def grasp_candidates(self, limit: int) -> Iterator[Grasp]:
        """Up to ``limit`` grasps, best first, made lazily."""
        ...

    def best_grasp(self) -> Grasp | None:
        """The first of ``grasp_candidates``, None if there is none."""
        ...

    def mean_height(self) -> np.ndarray:
        """(J, K) observed surface height per cell of ``spec``, NaN where unseen."""
        ...

    def entropy(self) -> np.ndarray:
        """(J, K) quality entropy per cell (nats)."""
        ...

    @property
    def observation_count(self) -> np.ndarray:
        """(J, K) observations per cell."""
        ...


@runtime_checkable
class PickingArm(Protocol):
    """The arm the pick loop drives (``arm.panda.PandaArm``): its wrist camera reaches at a
    commanded velocity, then it executes a grasp. Positions are world metres (z up)."""

    speed_mps: float
    control_period_s: float
    grasp_width_margin_m: float

    @property
    def camera_xyz(self) -> np.ndarray:
        """The wrist camera's optical centre."""
        ...

    @property
    def sim_time_s(self) -> float:
        """Simulated seconds since ``move_to_start``."""
        ...

    def reseed(self, seed: int) -> None:
        """Restart the start jitter's stream (a new pile)."""
        ...

    def move_to_start(self) -> None:
        """Put the camera at the (jittered) start of a reach; resets ``sim_time_s``."""
        ...

    def follow(self, velocity_xyz_mps, yaw_rate_radps: float = 0.0, dt_s: float | None = None
               ) -> FollowResult:
        """Move the camera at this velocity (and turn the wrist) for one control step."""
        ...

    def yaw_rate_toward(self, angle_rad: float) -> float:
        """The wrist's turn rate toward a grasp angle about world z."""
        ...

    def walls(self, heights_m: np.ndarray | None = None, origin_xy=(0.0, 0.0), cell_m: float = 0.005
              ) -> HeightField:
        """The bin's walls and floor, plus an observed surface, as the hand's clearance sees them."""
        ...

    def choose_grasp(self, candidates: Iterable[Grasp], surface: HeightField, grasp_depth_m: float,
                     min_grip_depth_m: float) -> ExecutableChoice | None:
        """The first candidate the hand can execute over ``surface`` (or the best, marked not)."""
        ...

    def opening_for(self, grasp: Grasp) -> float:
        """The fingers' opening for ``grasp``."""
        ...

    def execute_grasp(self, grasp: Grasp, surface: HeightField | None = None,
                      yaw_rad: float | None = None) -> GraspOutcome:
        """Pre-grasp, descend, close, lift and deliver; whether the drop bin got the object."""
        ...


@runtime_checkable
class PickBins(Protocol):
    """What the pick loop asks the task about its bins (``tasks.clutter_bin.ClutterBinEnv``,
    through ``env.unwrapped``)."""

    BIN_INNER_M: float
    objects: list

    def count_objects_in_bin(self) -> int:
        """Objects resting inside the pick bin."""
        ...

    def count_objects_in_drop_bin(self) -> int:
        """Objects delivered: inside the drop bin."""
        ...

