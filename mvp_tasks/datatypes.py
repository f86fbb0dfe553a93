"""The data that crosses layers: grasps and their maps, what the hand would strike, the grasp
the hand can execute, and what the arm reports. numpy only, importing nothing of this package but
its value checks, so every layer (perception, mapping, planning, the arm, the experiment) can share them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np

from mvp_tasks.validation import check_int, check_nonnegative, check_positive


class GraspReason(StrEnum):
    """Every way an executed grasp can end (``GraspOutcome.reason``), in the order reports list them."""

    SUCCESS = "success"
    MISSED = "missed"
    DROPPED = "dropped"
    COLLISION = "collision"
    UNREACHABLE = "unreachable"
    TIMEOUT = "timeout"
    #: the object stayed on the fingers after they opened over the drop bin: not delivered, though
    #: it may hang inside the drop bin while the hand holds it there
    STUCK = "stuck"


#: The values of :class:`GraspReason`.
GRASP_REASONS = tuple(reason.value for reason in GraspReason)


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


@dataclass(frozen=True)
class GridSpec:
    """Geometry and histogram layout of a grid map (Morrison et al. 2019, Table I).

    ``center_xy``: the grid's centre in the world, metres; ``size_m``: side of the square grid;
    ``cell_size_m``: side of one cell, must divide ``size_m``; ``quality_bins`` (N_q) and
    ``angle_bins`` (N_phi): histogram bins over quality [0, 1] and angle [0, pi);
    ``prior_count``: the count every joint bin starts at (>= 0; the authors' code uses 1).
    """

    center_xy: tuple[float, float] = (0.0, 0.0)
    size_m: float = 0.34
    cell_size_m: float = 0.005
    quality_bins: int = 10
    angle_bins: int = 18
    prior_count: float = 1.0

    def __post_init__(self) -> None:
        try:
            center = tuple(float(v) for v in self.center_xy)
        except (TypeError, ValueError):
            center = ()
        if len(center) != 2 or not all(math.isfinite(v) for v in center):
            raise ValueError(f"GridSpec.center_xy must be 2 finite numbers, got {self.center_xy!r}")
        object.__setattr__(self, "center_xy", center)
        size = check_positive("GridSpec.size_m", self.size_m)
        cell = check_positive("GridSpec.cell_size_m", self.cell_size_m)
        ratio = size / cell
        if round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-6:
            raise ValueError(
                f"GridSpec.cell_size_m must divide size_m into a whole number of cells, got "
                f"cell_size_m={self.cell_size_m!r} for size_m={self.size_m!r} ({ratio:.6g} cells)"
            )
        object.__setattr__(self, "size_m", size)
        object.__setattr__(self, "cell_size_m", cell)
        object.__setattr__(self, "quality_bins", check_int("GridSpec.quality_bins", self.quality_bins, 1))
        object.__setattr__(self, "angle_bins", check_int("GridSpec.angle_bins", self.angle_bins, 1))
        object.__setattr__(self, "prior_count", check_nonnegative("GridSpec.prior_count", self.prior_count))

    @property
    def cells(self) -> int:
        """Cells along each side (J = K)."""
        return round(self.size_m / self.cell_size_m)

    @property
    def shape(self) -> tuple[int, int]:
        """(J, K)."""
        return (self.cells, self.cells)

    @property
    def origin_xy(self) -> tuple[float, float]:
        """World xy of the grid's lower corner (the corner of cell (0, 0)), metres."""
        half = 0.5 * self.size_m
        return (self.center_xy[0] - half, self.center_xy[1] - half)

    def cell_centers_m(self) -> tuple[np.ndarray, np.ndarray]:
        """World x of the cell centres along axis 0 and world y along axis 1, each (J,)."""
        centers = (np.arange(self.cells) + 0.5) * self.cell_size_m
        return self.origin_xy[0] + centers, self.origin_xy[1] + centers

    def cell_of(self, xy) -> np.ndarray:
        """Integer cell indices (..., 2) ``(ix, iy)`` of world points ``xy`` (..., 2 or more), not
        clipped: a point off the grid gets an index outside ``[0, J)`` (see ``contains``)."""
        xy = np.asarray(xy, dtype=np.float64)[..., :2]
        return np.floor((xy - np.asarray(self.origin_xy)) / self.cell_size_m).astype(np.int64)

    def contains(self, ij: np.ndarray) -> np.ndarray:
        """Whether cell indices ``ij`` (..., 2) lie on the grid."""
        ij = np.asarray(ij)
        ix, iy, n = ij[..., 0], ij[..., 1], self.cells
        return (ix >= 0) & (ix < n) & (iy >= 0) & (iy < n)  # column by column: no reduction over an axis

    def quality_values(self) -> np.ndarray:
        """The value each quality bin stands for: its centre, (N_q,)."""
        return (np.arange(self.quality_bins) + 0.5) / self.quality_bins

    def angle_values_rad(self) -> np.ndarray:
        """The angle each angle bin stands for: its centre in [0, pi), (N_phi,)."""
        return (np.arange(self.angle_bins) + 0.5) * (np.pi / self.angle_bins)


@dataclass(frozen=True)
class HeightField:
    """What a hand coming down from above would strike: walls, the floor and the observed surface.

    The bin's inner square (side ``2 * bin_half_m``, centred on ``bin_center_xy``) is surrounded
    by walls ``wall_top_m`` high; points within ``wall_margin_m`` of a wall's inner face count
    as over it (tracking error and the contact offset); the floor is at z = 0. ``heights_m``
    (J, K) gives the observed surface over the cells of ``grid`` (``[ix, iy]``, x along axis 0, as
    the grid map), NaN where nothing was seen; None: walls and floor only.
    """

    bin_half_m: float
    wall_top_m: float
    wall_margin_m: float = 0.01
    bin_center_xy: tuple[float, float] = (0.0, 0.0)
    heights_m: np.ndarray | None = None
    grid: GridSpec | None = None

    def __post_init__(self) -> None:
        if self.heights_m is not None and (self.grid is None or self.heights_m.shape != self.grid.shape):
            shape = None if self.grid is None else self.grid.shape
            raise ValueError(f"HeightField.heights_m must have its grid's shape {shape}, got {self.heights_m.shape}")

    def fixtures_at(self, xy: np.ndarray) -> np.ndarray:
        """(N,) the height of the fixtures under world points ``xy`` (N, 2): the wall top over a
        wall (and beyond it), the floor (0) inside the bin."""
        return np.where(self.is_wall(xy), self.wall_top_m, 0.0)

    def surface_at(self, xy: np.ndarray) -> np.ndarray:
        """(N,) the observed surface under world points ``xy`` (N, 2); -inf where nothing was seen."""
        xy = np.asarray(xy, dtype=np.float64)
        h = np.full(len(xy), -np.inf)
        if self.heights_m is not None:
            idx = self.grid.cell_of(xy)
            on = self.grid.contains(idx)
            seen = self.heights_m[idx[on, 0], idx[on, 1]]
            h[on] = np.where(np.isfinite(seen), seen, -np.inf)
        return h

    def is_bare(self, xyz: np.ndarray, tolerance_m: float = 0.005) -> np.ndarray:
        """(N,) whether each surface point ``xyz`` (N, 3) is a fixture's own, within ``tolerance_m``
        above it: the floor inside the bin's inner square, a wall's top over a wall or beyond it
        (no object there is thinner than 1.3 cm)."""
        xyz = np.asarray(xyz, dtype=np.float64).reshape(-1, 3)
        rel = np.abs(xyz[:, :2] - np.asarray(self.bin_center_xy))
        fixture = np.where(np.maximum(rel[:, 0], rel[:, 1]) > self.bin_half_m, self.wall_top_m, 0.0)
        return xyz[:, 2] < fixture + tolerance_m

    def is_wall(self, xy: np.ndarray) -> np.ndarray:
        """(N,) whether each world point counts as over a wall (or outside the bin)."""
        rel = np.abs(np.asarray(xy, dtype=np.float64) - np.asarray(self.bin_center_xy))
        return np.maximum(rel[:, 0], rel[:, 1]) > self.bin_half_m - self.wall_margin_m


@dataclass(frozen=True)
class ExecutionRule:
    """When the hand can execute a top-down grasp: the settings ``arm.clearance.choose_executable`` reads.

    One rule serves the pick loop's choice and the ground-truth labels (``perception.train.labels``):
    the defaults are those of ``conf/arm/panda.yaml`` and ``conf/experiment/default.yaml`` (a test
    keeps them equal). ``grasp_depth_m``: how far below the surface the TCP is asked to go;
    ``min_grip_depth_m``: raised, how far below it the fingertips must still reach;
    ``width_margin_m``: added to the grasp's width for the opening, at most ``max_opening_m``;
    ``opening_fallback``: when a finger at that opening would come down on something, the grasp
    may be taken with the fingers fully open (``"full"``), at the narrowest opening 1 cm wider at
    a time that fits (``"steps"``), or not at all (``"none"``); closing from a wider opening, the
    fingers meet what they cleared before the contacts;
    ``min_tcp_height_m``: the TCP's floor; ``fixture_clearance_m``: over walls and floor;
    ``surface_parts``: see ``arm.clearance.lowest_tcp_height``; ``surface_clearance_m``: over the
    surface (negative: the hand may press that far into it, as the labels let it).
    """

    grasp_depth_m: float = 0.01
    min_grip_depth_m: float = 0.015
    width_margin_m: float = 0.01
    max_opening_m: float = 0.08
    min_tcp_height_m: float = 0.012
    fixture_clearance_m: float = 0.005
    surface_parts: str = "hand"
    surface_clearance_m: float = 0.0
    opening_fallback: str = "steps"


@dataclass(frozen=True)
class YawOption:
    """One of a grasp's two equivalent hand yaws (``angle_rad`` or ``angle_rad + pi``) and the
    metres the TCP must rise over its asked height for the hand to clear what lies below."""

    yaw_rad: float
    raised_m: float


@dataclass(frozen=True)
class ExecutableChoice:
    """The grasp the pick loop executes, decided once (``arm.clearance.choose_executable``).

    ``grasp``: the candidate as the map gave it (its centre on the observed surface); ``rank``: its
    place among the candidates (0: the best); ``tcp_xyz``: where the TCP is asked to go
    (``grasp_depth_m`` below that surface); ``opening_m``: the fingers' opening; ``yaws``: both
    equivalent yaws at that opening, each with its raise, in the order (``angle_rad``,
    ``angle_rad + pi``); ``executable``: whether the fingertips, raised that far, still grip;
    ``source``: where the grasp came from, the grid map's cells (``"map"``) or a blob of missing depth
    (``"missing_depth"``, ``mapping.missing_depth``); ``pregrasp_z_m``: when set, the pre-grasp is
    at least this high (a grasp of an object the camera cannot see comes down from above it), else
    ``pregrasp_height_m`` over the grasp. The arm executes it as it is; of the two yaws it takes the
    one with the least raise, then the shorter motion, or the other when the IK cannot reach the
    first (the clearance knows nothing of the arm's joints).
    """

    grasp: Grasp
    rank: int
    tcp_xyz: np.ndarray
    opening_m: float
    yaws: tuple[YawOption, ...]
    executable: bool
    source: str = "map"
    pregrasp_z_m: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "tcp_xyz", np.asarray(self.tcp_xyz, dtype=np.float64).reshape(3))
        if not self.yaws:
            raise ValueError("ExecutableChoice.yaws must hold at least one yaw")

    @property
    def least_raise(self) -> YawOption:
        """The yaw that needs the least raise (the first of equal ones)."""
        best = self.yaws[0]
        for option in self.yaws[1:]:
            if option.raised_m < best.raised_m - 1e-9:
                best = option
        return best

    @property
    def yaw_rad(self) -> float:
        return self.least_raise.yaw_rad

    @property
    def raised_m(self) -> float:
        return self.least_raise.raised_m


@dataclass(frozen=True)
class FollowResult:
    """One 10 Hz step of Cartesian velocity reaching.

    ``followed``: the camera moved as commanded (possibly ``clipped`` to the workspace);
    otherwise the arm held still for the step and ``reason`` says why: ``"joint_limit"``,
    ``"no_convergence"`` (no IK) or ``"velocity_limit"`` (the step needs
    joint speeds over the limits, e.g. near a singularity). ``camera_xyz``: the commanded
    camera position at the end of the step (world, m). Truthy when followed.
    """

    followed: bool
    reason: str
    camera_xyz: np.ndarray
    clipped: bool = False

    def __bool__(self) -> bool:
        return self.followed


#: Why a push goes the way it goes (``PushChoice.why``): off a wall, out of a corner, away from a
#: neighbour, toward the open bin.
PUSH_WAYS = ("wall", "corner", "neighbour", "open")


@dataclass(frozen=True)
class PushChoice:
    """A push as the arm executes it: the fingertips come down at ``start_xy`` with the TCP at
    ``tcp_z_m`` (lower if nothing stops them sooner), the finger axis at ``yaw_rad``, and drag
    ``distance_m`` along the unit ``direction_xy``; ``why``: one of :data:`PUSH_WAYS` (``arm.push_planning``);
    ``pregrasp_z_m``: as ``ExecutableChoice``'s, the TCP's least height above the push."""

    start_xy: np.ndarray
    direction_xy: np.ndarray
    distance_m: float
    tcp_z_m: float
    yaw_rad: float
    why: str
    pregrasp_z_m: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "start_xy", np.asarray(self.start_xy, dtype=np.float64).reshape(2))
        object.__setattr__(self, "direction_xy", np.asarray(self.direction_xy, dtype=np.float64).reshape(2))
        if abs(np.linalg.norm(self.direction_xy) - 1.0) > 1e-6:
            raise ValueError(f"PushChoice.direction_xy must be a unit vector, got {self.direction_xy}")
        if self.why not in PUSH_WAYS:
            raise ValueError(f"PushChoice.why must be one of {PUSH_WAYS}, got {self.why!r}")

    @property
    def end_xy(self) -> np.ndarray:
        return self.start_xy + self.distance_m * self.direction_xy

    def to_json(self) -> dict:
        return {"start_xy": np.round(self.start_xy, 4).tolist(), "direction_xy": np.round(self.direction_xy, 4).tolist(),
                "distance_m": self.distance_m, "tcp_z_m": round(self.tcp_z_m, 4), "yaw_rad": round(self.yaw_rad, 4),
                "why": self.why, **({} if self.pregrasp_z_m is None else {"pregrasp_z_m": self.pregrasp_z_m})}


#: Every way a push can end (``PushOutcome.status``): its drag done, or stopped.
PUSH_STATUSES = ("done", "collision", "unreachable", "timeout")


@dataclass(frozen=True)
class PushOutcome:
    """How one push ended (``arm.pushing``): ``status`` (:data:`PUSH_STATUSES`);
    ``sim_time_s``: the arm's clock when the drag ended (from the start of the reach) and
    ``retreat_time_s`` the time to back off after it; ``touched``: the fingertips met an object
    on the way down; ``peak_fixture_force_n``, ``struck_link``, ``struck_fixture``: as for a grasp."""

    status: str
    sim_time_s: float
    retreat_time_s: float = 0.0
    touched: bool = False
    detail: str = ""
    peak_fixture_force_n: float = 0.0
    struck_link: str = ""
    struck_fixture: str = ""

    def __post_init__(self) -> None:
        if self.status not in PUSH_STATUSES:
            raise ValueError(f"PushOutcome.status must be one of {PUSH_STATUSES}, got {self.status!r}")


@dataclass(frozen=True)
class GraspOutcome:
    """How one ``execute_grasp`` ended; ``success`` is ``reason == "success"``.

    ``sim_time_s``: simulated seconds from the start of the reach (``move_to_start``) until
    the gripper had closed, or until the attempt was abandoned (the paper's time per pick);
    ``transport_time_s``: simulated seconds after that (lift, transport, release, or the
    retreat after a failure), reported separately as the paper did.
    ``object_index``: the object held after closing (index into ``env.objects``), if any;
    ``opening_m``: the finger opening once closed, ``finger_angle_rad`` the measured
    direction of the finger axis about world z just before closing ([0, pi), to compare
    with the grasp's ``angle_rad``); ``peak_fixture_force_n``: the largest
    contact force between the robot and the bins or the ground during the attempt;
    ``depth_raised_m``: how far the grasp was raised to keep the fingertips off the floor
    (``min_tcp_height_m``) and the hand above the bin walls;
    ``detail``: a few words on a failure; ``phase``: where the attempt ended ("plan",
    "pregrasp", "descent", "close", "lift", "transport", "release"); for a collision
    ``struck_link`` and ``struck_fixture`` name the robot link and the fixture (bin wall or
    floor, ground) that met over ``collision_force_n``.
    """

    reason: str
    sim_time_s: float
    transport_time_s: float = 0.0
    object_index: int | None = None
    opening_m: float = float("nan")
    finger_angle_rad: float = float("nan")
    peak_fixture_force_n: float = 0.0
    depth_raised_m: float = 0.0
    detail: str = ""
    phase: str = ""
    struck_link: str = ""
    struck_fixture: str = ""
    success: bool = field(init=False)

    def __post_init__(self) -> None:
        if self.reason not in GRASP_REASONS:
            raise ValueError(f"GraspOutcome.reason must be one of {GRASP_REASONS}, got {self.reason!r}")
        object.__setattr__(self, "reason", GraspReason(self.reason))
        object.__setattr__(self, "success", self.reason == GraspReason.SUCCESS)
