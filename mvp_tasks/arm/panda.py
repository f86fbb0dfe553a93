"""The Panda of ClutterBin-v1 driven as in Morrison et al. 2019: velocity reaching, then a grasp.

Reaching (as in the paper's experiments): the wrist camera starts ``z_max_m`` = 0.5 m above the bin,
pointing straight down, its start jittered by a seeded N(0, 5 cm); a viewpoint controller then
commands a Cartesian camera velocity at 10 Hz (0.1 m/s) until the camera is down at
``z_min_m`` = 0.2 m. Each 0.1 s step is one differential-IK solve on the camera link; the
joint targets in between are interpolated at the physics rate (100 Hz) and fed to the
joint PD drives with a velocity feed-forward, so the camera follows the commanded line.

Grasping: pre-grasp ``pregrasp_height_m`` above the grasp with the fingers' yaw aligned;
open to the grasp width (plus a margin, 0 by default); the final descent along a straight-line joint path
timed with TOPP-RA (Pham & Pham 2018) under the Panda's joint velocity and acceleration
limits; close; lift; transport to the drop bin; release. Every motion of the grasp is timed
that way. Success is the drop bin holding one more object.

The arm keeps its own simulated clock (``sim_time_s``), reset by ``move_to_start``.
It drives the joints' PD targets directly and steps physics through
``env.step_physics``; it never calls ``env.step``, so the env's control mode is irrelevant.
"""

from __future__ import annotations

import numpy as np

from mvp_tasks.arm.clearance import (
    OPENING_FALLBACKS,
    SURFACE_PARTS,
    HandShape,
    footprint_samples,
    lowest_tcp_height,
)
from mvp_tasks.arm.contacts import ContactMonitor
from mvp_tasks.arm.grasping import Grasping
from mvp_tasks.arm.kinematics import DifferentialIK
from mvp_tasks.arm.motion import JointMotion
from mvp_tasks.arm.pushing import Pushing
from mvp_tasks.arm.reaching import Reaching
from mvp_tasks.arm.timing import (
    PANDA_ACCELERATION_LIMITS_RADPS2,
    PANDA_VELOCITY_LIMITS_RADPS,
    TimedPath,
)
from mvp_tasks.arm.tuning import (
    N_ARM,
    WALL_MARGIN_M,
)
from mvp_tasks.datatypes import GridSpec, HeightField
from mvp_tasks.interfaces import PANDA_MAX_OPENING_M
from mvp_tasks.tasks.robot import HOME_QPOS
from mvp_tasks.validation import (
    check_below,
    check_bool,
    check_choice,
    check_fraction,
    check_in_range,
    check_nonnegative,
    check_positive,
)

#: The start jitter laws of ``PandaArm.start_jitter``.
START_JITTERS = ("normal", "uniform")


class PandaArm(Reaching, Grasping, Pushing, JointMotion):
    """The Panda + wrist camera of ClutterBin-v1 (Hydra schema = this constructor).

    Pass the env at construction (``instantiate(cfg.arm, env=env)``) or later with
    ``attach(env)``. Distances in metres, world frame (z up, origin at the bin floor's
    centre).

    ``speed_mps``: the reaching speed the caller multiplies the controller's unit directions by
    (the paper: 0.1 m/s); ``control_period_s``: the default ``follow`` step (10 Hz);
    ``z_max_m`` / ``z_min_m``: the camera's start and final heights; the camera is kept inside them and
    within ``workspace_half_xy_m`` of the bin centre; ``start_xy_m`` + a seeded draw of
    ``start_jitter_m`` (``start_jitter="normal"``: N(0, start_jitter_m) per axis, the authors'
    code, clipped to the workspace; ``"uniform"``: +-start_jitter_m): the start.
    ``pregrasp_height_m``: above the grasp; the fingers open to
    ``width + grasp_width_margin_m``, at most ``max_opening_m``, or, when a finger would come down
    on something there, wider by ``opening_fallback`` (``full``: fully; ``steps``: 1 cm at a time;
    ``none``: not); ``min_tcp_height_m``: the lowest
    fingertip centre (TCP) above the bin floor a grasp may ask for (the fingertips reach ~1 cm
    below it); ``lift_height_m``: TCP height of the lift and transport; ``release_height_m``:
    the TCP goes down to this height over the drop bin before the fingers open (an object
    released from the transport height bounces out); ``retreat_after_release``: after the
    fingers open, the hand retreats straight up to ``lift_height_m`` before the delivery is
    judged, so that an object resting in the drop bin against a finger is delivered and one
    hanging on a finger goes up with it (``stuck``), as the paper's scales would weigh the one and
    not the other (False: judged at the release pose, any finger contact ``stuck``);
    ``open_before_approach``: the fingers take a grasp's opening (a push's: closed) before the move
    to its pre-grasp, as the authors' code sets the gripper to the grasp's width before
    ``goto_pose`` (False: at the pre-grasp, the fingers still fully open from the last release on
    the way there); ``velocity_scale`` /
    ``acceleration_scale``: fractions of the Panda's joint limits for the timed motions;
    ``gripper_speed_mps``: the rate the opening changes; ``collision_force_n``: a contact force
    between robot and bins/ground above this aborts the motion (``"collision"``);
    ``contact_stop_force_n``: the descent stops when the robot presses an object this hard (as a
    real arm's contact threshold would), and the gripper closes there; ``settle_timeout_s``: how
    long a motion may take to converge after its trajectory (else ``"timeout"``);
    ``avoid_walls``: raise a grasp until the hand and the fingers at their opening (the Panda
    hand is ~20 cm long along the finger axis) clear the bin walls and the floor by
    ``wall_clearance_m`` and the observed surface it is given (``arm.clearance``), the observed
    surface by the fingers only (``surface_parts="fingers"``: the palm pushes aside the objects
    it meets, and stops on contact) or by the whole hand (``"hand"``), which may press
    ``surface_give_m`` into that surface (objects yield to the hand; walls and floor do not);
    ``approach_speed_mps``: the TCP's top speed on the way from the last view to the pre-grasp
    (the paper's end-effector speed, so that every controller approaches as it reaches; None: the
    joint limits alone);
    ``squeeze_m``: when closing, the fingers' drive target goes this far past closed (below the
    joint's lower limit, 0), so that each finger keeps pressing on what it holds with the drive's
    stiffness (1000 N/m) times half the object's width plus ``squeeze_m``;
    ``push_speed_mps`` / ``push_press_m``: a push's drag speed, and how far below where the
    fingertips met the object it drags (``arm.pushing``); ``seed``: the start jitter's stream.
    """

    def __init__(self, env=None, speed_mps: float = 0.1, control_period_s: float = 0.1,
                 z_max_m: float = 0.5, z_min_m: float = 0.2, start_xy_m: tuple[float, float] = (0.0, 0.0),
                 start_jitter_m: float = 0.05, start_jitter: str = "normal", workspace_half_xy_m: float = 0.15,
                 pregrasp_height_m: float = 0.05, grasp_width_margin_m: float = 0.01,
                 max_opening_m: float = PANDA_MAX_OPENING_M, opening_fallback: str = "steps",
                 min_tcp_height_m: float = 0.012,
                 lift_height_m: float = 0.25, release_height_m: float = 0.15, retreat_after_release: bool = True,
                 open_before_approach: bool = False,
                 velocity_scale: float = 0.5,
                 acceleration_scale: float = 0.5,
                 gripper_speed_mps: float = 0.1, collision_force_n: float = 50.0,
                 contact_stop_force_n: float = 20.0, settle_timeout_s: float = 1.0,
                 avoid_walls: bool = True, wall_clearance_m: float = 0.005, surface_parts: str = "hand",
                 surface_give_m: float = 0.0, approach_speed_mps: float | None = 0.1, squeeze_m: float = 0.01,
                 push_speed_mps: float = 0.05, push_press_m: float = 0.005, seed: int = 0):
        positive = dict(speed_mps=speed_mps, control_period_s=control_period_s, z_max_m=z_max_m,
                        z_min_m=z_min_m, pregrasp_height_m=pregrasp_height_m,
                        min_tcp_height_m=min_tcp_height_m, lift_height_m=lift_height_m,
                        release_height_m=release_height_m,
                        gripper_speed_mps=gripper_speed_mps, collision_force_n=collision_force_n,
                        contact_stop_force_n=contact_stop_force_n, settle_timeout_s=settle_timeout_s,
                        workspace_half_xy_m=workspace_half_xy_m, push_speed_mps=push_speed_mps,
                        squeeze_m=squeeze_m)
        for name, value in positive.items():
            check_positive(f"arm.{name}", value)
        check_below("arm.z_min_m", z_min_m, "arm.z_max_m", z_max_m)
        check_fraction("arm.velocity_scale", velocity_scale)
        check_fraction("arm.acceleration_scale", acceleration_scale)
        check_in_range("arm.max_opening_m", max_opening_m, 0.0, PANDA_MAX_OPENING_M, "m", low_open=True)
        for name, value in dict(start_jitter_m=start_jitter_m, grasp_width_margin_m=grasp_width_margin_m,
                                wall_clearance_m=wall_clearance_m, push_press_m=push_press_m,
                                surface_give_m=surface_give_m).items():
            check_nonnegative(f"arm.{name}", value)
        self.speed_mps = float(speed_mps)
        self.control_period_s = float(control_period_s)
        self.z_max_m, self.z_min_m = float(z_max_m), float(z_min_m)
        self.start_xy_m = np.asarray(start_xy_m, dtype=np.float64).reshape(2)
        self.start_jitter_m = float(start_jitter_m)
        self.start_jitter = check_choice("arm.start_jitter", start_jitter, START_JITTERS)
        self.workspace_half_xy_m = float(workspace_half_xy_m)
        self.pregrasp_height_m = float(pregrasp_height_m)
        self.grasp_width_margin_m = float(grasp_width_margin_m)
        self.max_opening_m = float(max_opening_m)
        self.opening_fallback = check_choice("arm.opening_fallback", opening_fallback, OPENING_FALLBACKS)
        self.min_tcp_height_m = float(min_tcp_height_m)
        self.lift_height_m = float(lift_height_m)
        self.release_height_m = float(release_height_m)
        self.retreat_after_release = check_bool("arm.retreat_after_release", retreat_after_release)
        self.open_before_approach = check_bool("arm.open_before_approach", open_before_approach)
        self.velocity_limits_radps = PANDA_VELOCITY_LIMITS_RADPS * velocity_scale
        self.acceleration_limits_radps2 = PANDA_ACCELERATION_LIMITS_RADPS2 * acceleration_scale
        self.gripper_speed_mps = float(gripper_speed_mps)
        self.collision_force_n = float(collision_force_n)
        self.contact_stop_force_n = float(contact_stop_force_n)
        self.settle_timeout_s = float(settle_timeout_s)
        self.avoid_walls = check_bool("arm.avoid_walls", avoid_walls)
        self.wall_clearance_m = float(wall_clearance_m)
        self.surface_parts = check_choice("arm.surface_parts", surface_parts, SURFACE_PARTS)
        self.surface_give_m = float(surface_give_m)
        self.approach_speed_mps = None if approach_speed_mps is None else check_positive(
            "arm.approach_speed_mps", approach_speed_mps)
        self.squeeze_m = float(squeeze_m)
        self.push_speed_mps, self.push_press_m = float(push_speed_mps), float(push_press_m)
        self.reseed(seed)
        #: Set to a list to record (sim_time_s, camera_xyz, tcp_xyz) after every physics step.
        self.trace: list | None = None
        #: Set to a function of no arguments to call after every physics step (``experiment.grasp_trials``).
        self.on_step = None
        #: The timed joint paths of the last ``execute_grasp``, by phase ("pregrasp", "descent", ...).
        self.timed_paths: dict[str, TimedPath] = {}
        self._env = None
        self._robot = None
        self._model = None
        self._steps = 0
        if env is not None:
            self.attach(env)

    # ------------------------------------------------------------------ set-up

    def reseed(self, seed: int) -> None:
        """Restart the start-jitter stream."""
        self._rng = np.random.default_rng(seed)

    def attach(self, env) -> None:
        """Drive the robot of ``env`` (a ClutterBin-v1 env, wrapped or not)."""
        self._env = env.unwrapped
        self._robot = None

    def _bind(self) -> None:
        """(Re)read the robot's handles: a reset rebuilds the scene, and the robot with it."""
        if self._env is None:
            raise RuntimeError("PandaArm has no env: pass env= to the constructor or call attach(env)")
        env = self._env
        if env.agent.robot is self._robot:
            return
        self._robot = env.agent.robot
        art = self._robot._objs[0]
        self._art = art
        links = art.get_links()
        names = [link.name for link in links]

        def index(suffix):
            return next(i for i, n in enumerate(names) if n.endswith(suffix))

        if self._model is None:  # the kinematic model is the same for every rebuild of the scene
            self._model = art.create_pinocchio_model()
        limits = np.asarray(art.get_qlimits(), dtype=np.float64)
        base = art.get_root_pose().to_transformation_matrix()
        self._camera_link = links[index("camera_link")]
        self._tcp_link = links[index("panda_hand_tcp")]
        self._finger_links = (links[index("panda_leftfinger")], links[index("panda_rightfinger")])
        self._ik_camera = DifferentialIK(self._model, index("camera_link"), N_ARM, limits[:, 0], limits[:, 1],
                                         base, HOME_QPOS)
        self._ik_tcp = DifferentialIK(self._model, index("panda_hand_tcp"), N_ARM, limits[:, 0], limits[:, 1],
                                      base, HOME_QPOS)
        self._finger_limits = limits[N_ARM:, :]
        self._joints = art.get_active_joints()
        self._sim_dt = 1.0 / env.sim_freq
        fixtures = [a._objs[0].name for key, a in env.scene.actors.items()
                    if key == "ground" or key.startswith(("bin_", "drop_bin_"))]
        self._monitor = ContactMonitor([link.entity.name for link in links],
                                       links[index("panda_leftfinger")].entity.name,
                                       links[index("panda_rightfinger")].entity.name,
                                       fixtures, [a._objs[0].name for a in env.objects])
        self._bin_half_m = env.BIN_INNER_M / 2
        self._wall_top_m = env.BIN_WALL_HEIGHT_M
        q = self._qpos()
        self._q_cmd = q[:N_ARM].copy()
        self._finger_cmd = float(q[N_ARM])
        self._speeds = np.zeros(len(q))
        self._camera_ref = self._ik_camera.forward(q)
        self._home_camera_rotation = self._ik_camera.forward(np.concatenate([HOME_QPOS, q[N_ARM:]]))[:3, :3]
        self._hand = self._hand_shape(links)

    def _hand_shape(self, links) -> HandShape:
        """The hand's footprint (:class:`HandShape`) from its collision shapes, fingers at their current opening."""
        tcp_inv = np.linalg.inv(self._tcp_link.entity_pose.to_transformation_matrix())
        R0 = self.tcp_rotation(0.0)  # world offsets of a grasp at angle 0: finger axis along +x
        rigid = ("panda_link7", "panda_link8", "panda_hand", "camera_base_link", "camera_link")
        fingers = ("panda_leftfinger", "panda_rightfinger")
        parts = {"rigid": ([], []), "finger": ([], []), "side": []}
        for link in links:
            is_finger = link.name.endswith(fingers)
            if not (is_finger or link.name.endswith(rigid)):
                continue
            T_link = tcp_inv @ link.entity_pose.to_transformation_matrix()
            for shape in link.get_collision_shapes():
                if hasattr(shape, "half_size"):
                    v = np.array(np.meshgrid(*[[-h, h] for h in shape.half_size])).reshape(3, -1).T
                elif hasattr(shape, "get_vertices"):
                    v = np.asarray(shape.get_vertices()) * np.asarray(shape.scale)
                else:
                    continue
                T = T_link @ shape.local_pose.to_transformation_matrix()
                world = (v @ T[:3, :3].T + T[:3, 3]) @ R0.T
                xy, dz = footprint_samples(world)
                key = "finger" if is_finger else "rigid"
                parts[key][0].append(xy)
                parts[key][1].append(dz)
                if is_finger:
                    parts["side"].append(np.full(len(xy), np.sign(world[:, 0].mean())))
        return HandShape(np.concatenate(parts["rigid"][0]), np.concatenate(parts["rigid"][1]),
                         np.concatenate(parts["finger"][0]), np.concatenate(parts["finger"][1]),
                         np.concatenate(parts["side"]), self.opening_m)

    @property
    def hand_shape(self) -> HandShape:
        """The hand's footprint seen from above (see :mod:`mvp_tasks.arm.clearance`)."""
        self._bind()
        return self._hand

    def height_field(self, heights_m: np.ndarray | None = None, grid: GridSpec | None = None) -> HeightField:
        """What the hand would strike: the pick bin's walls and floor, with an observed surface
        ``heights_m`` over the cells of ``grid`` if given."""
        self._bind()
        return HeightField(self._bin_half_m, self._wall_top_m, WALL_MARGIN_M, (0.0, 0.0), heights_m, grid)

    def lowest_tcp_height(self, angle_rad: float, xy, opening_m: float, surface: HeightField | None = None
                          ) -> float:
        """The lowest TCP height at which the hand at this yaw, xy and opening clears ``surface``
        (default: the bin's walls and floor) and ``min_tcp_height_m``."""
        field = self.height_field() if surface is None else surface
        return max(self.min_tcp_height_m, lowest_tcp_height(self.hand_shape, field, xy, angle_rad, opening_m,
                                                            self.wall_clearance_m, -self.surface_give_m,
                                                            self.surface_parts))

    # ------------------------------------------------------------------ state

    @property
    def sim_time_s(self) -> float:
        """Simulated seconds on the arm's clock since the last ``move_to_start``."""
        return self._steps * self._sim_dt if self._robot is not None else 0.0

    @property
    def camera_xyz(self) -> np.ndarray:
        """The wrist camera's measured position in the world, metres."""
        self._bind()
        return np.asarray(self._camera_link.entity_pose.p, dtype=np.float64)

    @property
    def camera_target_xyz(self) -> np.ndarray:
        """Where ``follow`` has commanded the camera to be."""
        self._bind()
        return self._camera_ref[:3, 3].copy()

    @property
    def tcp_xyz(self) -> np.ndarray:
        """The fingertip centre (TCP) in the world, metres."""
        self._bind()
        return np.asarray(self._tcp_link.entity_pose.p, dtype=np.float64)

    @property
    def tcp_pose(self) -> np.ndarray:
        """The TCP's (4, 4) pose in the world: its z axis the approach, its y axis the finger axis."""
        self._bind()
        return np.asarray(self._tcp_link.entity_pose.to_transformation_matrix(), dtype=np.float64)

    @property
    def finger_entity_names(self) -> tuple[str, str]:
        """The simulator's entity names of the left and the right finger (to read their contacts)."""
        self._bind()
        return self._finger_links[0].entity.name, self._finger_links[1].entity.name

    def sync_to_state(self) -> None:
        """Command the joints where they are: after the simulator's state was set from outside
        (``env.set_state_dict``), the arm's commanded joints and fingers follow the measured ones."""
        self._bind()
        q = self._qpos()
        self._q_cmd = q[:N_ARM].copy()
        self._finger_cmd = float(q[N_ARM])
        self._hold()

    @property
    def opening_m(self) -> float:
        """The measured distance between the fingers."""
        self._bind()
        q = self._qpos()
        return float(q[N_ARM] + q[N_ARM + 1])

    @property
    def finger_angle_rad(self) -> float:
        """The measured direction of the finger-closing axis about world z, [0, pi) (fingers apart)."""
        self._bind()
        d = np.asarray(self._finger_links[1].entity_pose.p) - np.asarray(self._finger_links[0].entity_pose.p)
        return float(np.mod(np.arctan2(d[1], d[0]), np.pi))

    @property
    def reach_done(self) -> bool:
        """The camera is down at ``z_min_m`` (the paper's end of the reach)."""
        return bool(self.camera_target_xyz[2] <= self.z_min_m + 1e-6)

    def _qpos(self) -> np.ndarray:
        return np.asarray(self._art.get_qpos(), dtype=np.float64)

    def _q_full(self, q_arm: np.ndarray) -> np.ndarray:
        return np.concatenate([q_arm, self._qpos()[N_ARM:]])
