"""The plugin protocols the pick loop is written against: the detector, the viewpoint policy,
the grasp map, the arm, the bins and the wrist camera. The data they pass lives in
``mvp_tasks.datatypes`` (``GraspMaps`` and ``Grasp`` are re-exported here for plugin authors).

Pure Python / numpy: nothing here imports sapien or mani_skill, so a real robot that provides
these protocols runs the pick loop unchanged.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import Protocol, runtime_checkable

import numpy as np

from mvp_tasks.datatypes import (
    ExecutableChoice,
    ExecutionRule,
    FollowResult,
    Grasp,
    GraspMaps,
    GraspOutcome,
    GridSpec,
    HeightField,
    PushChoice,
    PushOutcome,
)
from mvp_tasks.sensors.camera import WristFrame

__all__ = ["PANDA_MAX_OPENING_M", "CroppedGraspMaps", "Grasp", "GraspMap", "GraspMaps", "GraspPredictor",
           "PickBins", "PickingArm", "ViewpointPolicy", "WristCamera"]

#: The Panda hand's maximum opening between the fingers, metres.
PANDA_MAX_OPENING_M = 0.08


@runtime_checkable
class GraspPredictor(Protocol):
    """A pixelwise grasp detector (GG-CNN or a user's own)."""

    def predict(self, depth_m: np.ndarray, K: np.ndarray) -> GraspMaps:
        """Grasp maps for ``depth_m`` (metres, NaN where invalid): either ``GraspMaps`` the size
        of ``depth_m``, or ``CroppedGraspMaps`` on the detector's own crop grid, as GG-CNN and
        the oracle give; ``experiment.observation.to_world`` takes both."""
        ...


@runtime_checkable
class CroppedGraspMaps(Protocol):
    """``GraspMaps`` on a detector's own grid (a crop of the frame, maybe resized): ``crop``
    maps its pixels to the frame's (``crop.image_grid()``: the frame's row and column of every
    output pixel), ``depth_m`` is the depth the detector saw there and ``valid`` where it was
    valid (``perception.ggcnn.GraspPrediction``)."""

    quality: np.ndarray
    angle_rad: np.ndarray
    width_px: np.ndarray
    depth_m: np.ndarray
    valid: np.ndarray
    crop: object


@runtime_checkable
class ViewpointPolicy(Protocol):
    """Chooses where the wrist camera goes next while the arm reaches down.

    The pick loop calls ``reset(start_xyz)`` once per attempt, then at every control step
    (10 Hz): ``wants_observation(camera_xyz)`` (if True it renders a frame, predicts and adds it
    to the grasp map) and ``command(grasp_map, camera_xyz)``; it stops reaching when ``command``
    returns None and executes the first of ``grasp_map.grasp_candidates(...)`` the hand can
    execute. Positions are camera positions in the world frame (z up, metres above the bin floor).
    """

    def reset(self, start_xyz: np.ndarray) -> None:
        """Start an attempt from ``start_xyz`` (forget the previous one)."""
        ...

    def wants_observation(self, camera_xyz: np.ndarray) -> bool:
        """Whether to take a view from ``camera_xyz`` at this control step."""
        ...

    def command(self, grasp_map: GraspMap, camera_xyz: np.ndarray) -> np.ndarray | None:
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
    (``mapping.single_frame.SingleFrameGrasps``): the ``map`` config group. ``spec``: the cells
    its per-cell arrays cover."""

    spec: GridSpec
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

    def height_field(self, heights_m: np.ndarray | None = None, grid: GridSpec | None = None) -> HeightField:
        """What the hand would strike: the bin's walls and floor, plus an observed surface
        ``heights_m`` over the cells of ``grid`` if given."""
        ...

    def choose_grasp(self, candidates: Iterable[Grasp], field: HeightField, grasp_depth_m: float,
                     min_grip_depth_m: float) -> ExecutableChoice | None:
        """The first candidate the hand can execute over ``field`` (or the best, marked not)."""
        ...

    def execution_rule(self, grasp_depth_m: float, min_grip_depth_m: float) -> ExecutionRule:
        """The rule ``choose_grasp`` decides by (the ground truth's labels follow it)."""
        ...

    def execute(self, choice: ExecutableChoice) -> GraspOutcome:
        """Pre-grasp, descend, close, lift and deliver the choice as it is; whether the drop bin got it."""
        ...

    def choose_push(self, field: HeightField, xy, distance_m: float) -> PushChoice | None:
        """A push that drags the object at ``xy`` free over ``field``, or None when the hand clears none."""
        ...

    def push(self, choice: PushChoice) -> PushOutcome:
        """Make the push; how it ended."""
        ...


@runtime_checkable
class PickBins(Protocol):
    """What the pick loop asks the task about its bins and objects (``tasks.clutter_bin.ClutterBinEnv``,
    through ``env.unwrapped``)."""

    BIN_INNER_M: float

    @property
    def object_count(self) -> int:
        """Objects in the pile (in the bin or not)."""
        ...

    def object_name(self, index: int) -> str:
        """The name of object ``index`` of the pile."""
        ...

    def count_objects_in_bin(self) -> int:
        """Objects resting inside the pick bin."""
        ...

    def count_objects_in_drop_bin(self) -> int:
        """Objects delivered: inside the drop bin."""
        ...

    def object_poses(self) -> np.ndarray:
        """(N, 7) each object's position and orientation quaternion (w first)."""
        ...

    def object_fates(self) -> dict[str, str]:
        """Where each object of the pile is now (``fates.Fate``), by name."""
        ...

    def object_lies(self) -> dict[str, str]:
        """How each object in the pick bin lies now (``fates.Lie``), by name."""
        ...

    def object_materials(self) -> dict[str, str]:
        """Each object's material (``objects.model.MATERIALS``), by name."""
        ...


@runtime_checkable
class WristCamera(Protocol):
    """Where the pick loop's frames come from (``ClutterBinEnv``: the Panda's wrist camera)."""

    def read_wrist_frame(self) -> WristFrame:
        """The current depth frame, with its intrinsics and the camera's pose."""
        ...
