"""The Panda of ClutterBin-v1 driven as in Morrison et al. 2019: velocity reaching, then a grasp.

Reaching (as in the paper's experiments): the wrist camera starts ``z_max_m`` = 0.5 m above the bin,
pointing straight down, its start jittered by a seeded +-5 cm; a viewpoint controller then
commands a Cartesian camera velocity at 10 Hz (0.1 m/s) until the camera is down at
``z_min_m`` = 0.2 m. Each 0.1 s step is one differential-IK solve on the camera link; the
joint targets in between are interpolated at the physics rate (100 Hz) and fed to the
joint PD drives with a velocity feed-forward, so the camera follows the commanded line.

Grasping: pre-grasp ``pregrasp_height_m`` above the grasp with the fingers' yaw aligned;
open to the grasp width plus a margin; the final descent along a straight-line joint path
timed with TOPP-RA (Pham & Pham 2018) under the Panda's joint velocity and acceleration
limits; close; lift; transport to the drop bin; release. Every motion of the grasp is timed
that way. Success is the drop bin holding one more object.

The arm keeps its own simulated clock (``sim_time_s``), reset by ``move_to_start``.
It drives the joints' PD targets directly and steps physics through
``env.step_physics``; it never calls ``env.step``, so the env's control mode is irrelevant.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from mvp_tasks.arm.clearance import (
    SURFACE_PARTS,
    ExecutableChoice,
    HandShape,
    HeightField,
    choose_executable,
    footprint_samples,
    lowest_tcp_height,
)
from mvp_tasks.arm.contacts import ContactMonitor, ContactReading
from mvp_tasks.arm.kinematics import DifferentialIK, interpolate_poses, rotation_z
from mvp_tasks.arm.outcome import FollowResult, GraspOutcome
from mvp_tasks.arm.timing import (
    PANDA_ACCELERATION_LIMITS_RADPS2,
    PANDA_VELOCITY_LIMITS_RADPS,
    TimedPath,
    time_joint_path,
)
from mvp_tasks.interfaces import PANDA_MAX_OPENING_M, Grasp
from mvp_tasks.tasks.clutter_bin import HOME_QPOS

_N_ARM = 7
#: Finger drive target when closing: below the joint's lower limit (0) so that the fingers
#: keep squeezing with stiffness * (q + offset) on whatever they hold.
_FINGER_SQUEEZE_TARGET_M = -0.01
#: A motion has converged when every joint is this close to its target and nearly still
#: (loose enough for the sag a held object causes; the start pose waits for a tighter fit).
_CONVERGED_RAD = 3e-3
_START_CONVERGED_RAD = 2e-4
_STILL_RADPS = 0.02
_STILL_FINGER_MPS = 2e-3
#: Fingers this far behind their ramping target, and still, are blocked by what they hold.
_BLOCKED_M = 3e-3
#: Hand points closer than this (horizontally) to a wall's inner face count as over the wall:
#: tracking error and PhysX's contact offset (4 mm) together.
_WALL_MARGIN_M = 0.01
#: Cartesian spacing of the IK waypoints of a straight-line motion.
_PATH_STEP_M = 0.01
_PATH_STEP_RAD = 0.05


#: The start jitter laws of ``PandaArm.start_jitter``.
START_JITTERS = ("normal", "uniform")


class PandaArm:
    """The Panda + wrist camera of ClutterBin-v1 (Hydra schema = this constructor).

    Pass the env at construction (``instantiate(cfg.arm, env=env)``) or later with
    ``attach(env)``. Distances in metres, world frame (z up, origin at the bin floor's
    centre).

    ``speed_mps``: the reaching speed the caller multiplies the controller's unit
    directions by (the paper: 0.1 m/s); ``control_period_s``: the default ``follow`` step
    (10 Hz); ``z_max_m`` / ``z_min_m``: the camera's start and final heights; the camera is
    kept inside them and within ``workspace_half_xy_m`` of the bin centre; ``start_xy_m`` +
    a seeded draw of ``start_jitter_m`` (``start_jitter="normal"``: N(0, start_jitter_m) per
    axis, the authors' code, clipped to the workspace; ``"uniform"``: +-start_jitter_m): the start. ``pregrasp_height_m``: above the grasp;
    the fingers open to ``width + grasp_width_margin_m``, at most ``max_opening_m``;
    ``min_tcp_height_m``: the lowest fingertip centre (TCP) above the bin floor a grasp may
    ask for (the fingertips reach ~1 cm below it); ``lift_height_m``: TCP height of the lift
    and transport; ``release_height_m``: the TCP goes down to this height over the drop bin
    before the fingers open (an object released from the transport height bounces out); ``velocity_scale`` / ``acceleration_scale``: fractions of the Panda's
    joint limits for the timed motions; ``gripper_speed_mps``: the rate the opening
    changes; ``collision_force_n``: a contact force between robot and bins/ground above this
    aborts the motion (``"collision"``); ``contact_stop_force_n``: the descent stops when
    the robot presses an object this hard (as a real arm's contact threshold would), and
    the gripper closes there; ``settle_timeout_s``: how long a motion may take to converge
    after its trajectory (else ``"timeout"``); ``avoid_walls``: raise a grasp until the hand
    and the fingers at their opening (the Panda hand is ~20 cm long along the finger axis) clear
    the bin walls and the floor by ``wall_clearance_m`` and the observed surface it is given
    (``arm.clearance``), the observed surface by the fingers only (``surface_parts="fingers"``:
    the palm pushes aside the objects it meets, and stops on contact) or by the whole hand
    (``"hand"``); ``seed``: the start jitter's stream.
    """

    def __init__(self, env=None, speed_mps: float = 0.1, control_period_s: float = 0.1,
                 z_max_m: float = 0.5, z_min_m: float = 0.2, start_xy_m: tuple[float, float] = (0.0, 0.0),
                 start_jitter_m: float = 0.05, start_jitter: str = "normal", workspace_half_xy_m: float = 0.15,
                 pregrasp_height_m: float = 0.05, grasp_width_margin_m: float = 0.0,
                 max_opening_m: float = PANDA_MAX_OPENING_M, min_tcp_height_m: float = 0.012,
                 lift_height_m: float = 0.25, release_height_m: float = 0.15, velocity_scale: float = 0.5,
                 acceleration_scale: float = 0.5,
                 gripper_speed_mps: float = 0.1, collision_force_n: float = 50.0,
                 contact_stop_force_n: float = 20.0, settle_timeout_s: float = 1.0,
                 avoid_walls: bool = True, wall_clearance_m: float = 0.005, surface_parts: str = "hand",
                 seed: int = 0):
        positive = dict(speed_mps=speed_mps, control_period_s=control_period_s, z_max_m=z_max_m,
                        z_min_m=z_min_m, pregrasp_height_m=pregrasp_height_m, max_opening_m=max_opening_m,
                        min_tcp_height_m=min_tcp_height_m, lift_height_m=lift_height_m,
                        release_height_m=release_height_m,
                        velocity_scale=velocity_scale, acceleration_scale=acceleration_scale,
                        gripper_speed_mps=gripper_speed_mps, collision_force_n=collision_force_n,
                        contact_stop_force_n=contact_stop_force_n, settle_timeout_s=settle_timeout_s,
                        workspace_half_xy_m=workspace_half_xy_m)
        for name, value in positive.items():
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"arm.{name} must be a positive number, got {value!r}")
        if z_min_m >= z_max_m:
            raise ValueError(f"arm.z_min_m must be below arm.z_max_m={z_max_m}, got {z_min_m}")
        if not 0 < velocity_scale <= 1 or not 0 < acceleration_scale <= 1:
            raise ValueError(f"arm.velocity_scale and arm.acceleration_scale must be in (0, 1], got "
                             f"{velocity_scale} and {acceleration_scale}")
        if max_opening_m > PANDA_MAX_OPENING_M:
            raise ValueError(f"arm.max_opening_m must be <= {PANDA_MAX_OPENING_M}, got {max_opening_m}")
        for name, value in dict(start_jitter_m=start_jitter_m, grasp_width_margin_m=grasp_width_margin_m,
                                wall_clearance_m=wall_clearance_m).items():
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"arm.{name} must be a number >= 0, got {value!r}")
        self.speed_mps = float(speed_mps)
        self.control_period_s = float(control_period_s)
        self.z_max_m, self.z_min_m = float(z_max_m), float(z_min_m)
        self.start_xy_m = np.asarray(start_xy_m, dtype=np.float64).reshape(2)
        self.start_jitter_m = float(start_jitter_m)
        if start_jitter not in START_JITTERS:
            raise ValueError(f"arm.start_jitter must be one of {list(START_JITTERS)}, got {start_jitter!r}")
        self.start_jitter = start_jitter
        self.workspace_half_xy_m = float(workspace_half_xy_m)
        self.pregrasp_height_m = float(pregrasp_height_m)
        self.grasp_width_margin_m = float(grasp_width_margin_m)
        self.max_opening_m = float(max_opening_m)
        self.min_tcp_height_m = float(min_tcp_height_m)
        self.lift_height_m = float(lift_height_m)
        self.release_height_m = float(release_height_m)
        self.velocity_limits_radps = PANDA_VELOCITY_LIMITS_RADPS * velocity_scale
        self.acceleration_limits_radps2 = PANDA_ACCELERATION_LIMITS_RADPS2 * acceleration_scale
        self.gripper_speed_mps = float(gripper_speed_mps)
        self.collision_force_n = float(collision_force_n)
        self.contact_stop_force_n = float(contact_stop_force_n)
        self.settle_timeout_s = float(settle_timeout_s)
        self.avoid_walls = bool(avoid_walls)
        self.wall_clearance_m = float(wall_clearance_m)
        if surface_parts not in SURFACE_PARTS:
            raise ValueError(f"arm.surface_parts must be one of {SURFACE_PARTS}, got {surface_parts!r}")
        self.surface_parts = surface_parts
        self.reseed(seed)
        #: Set to a list to record (sim_time_s, camera_xyz, tcp_xyz) after every physics step.
        self.trace: list | None = None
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
        self._ik_camera = DifferentialIK(self._model, index("camera_link"), _N_ARM, limits[:, 0], limits[:, 1],
                                         base, HOME_QPOS)
        self._ik_tcp = DifferentialIK(self._model, index("panda_hand_tcp"), _N_ARM, limits[:, 0], limits[:, 1],
                                      base, HOME_QPOS)
        self._finger_limits = limits[_N_ARM:, :]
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
        self._q_cmd = q[:_N_ARM].copy()
        self._finger_cmd = float(q[_N_ARM])
        self._speeds = np.zeros(len(q))
        self._camera_ref = self._ik_camera.forward(q)
        self._home_camera_rotation = self._ik_camera.forward(np.concatenate([HOME_QPOS, q[_N_ARM:]]))[:3, :3]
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

    def walls(self, heights_m: np.ndarray | None = None, origin_xy=(0.0, 0.0), cell_m: float = 0.005
              ) -> HeightField:
        """The pick bin's walls and floor, with an observed surface ``heights_m`` inside if given."""
        self._bind()
        return HeightField(self._bin_half_m, self._wall_top_m, _WALL_MARGIN_M, (0.0, 0.0), heights_m,
                           tuple(origin_xy), cell_m)

    def lowest_tcp_height(self, angle_rad: float, xy, opening_m: float, surface: HeightField | None = None
                          ) -> float:
        """The lowest TCP height at which the hand at this yaw, xy and opening clears ``surface``
        (default: the bin's walls and floor) and ``min_tcp_height_m``."""
        field = self.walls() if surface is None else surface
        return max(self.min_tcp_height_m, lowest_tcp_height(self.hand_shape, field, xy, angle_rad, opening_m,
                                                            self.wall_clearance_m, 0.0, self.surface_parts))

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
    def hand_yaw_rad(self) -> float:
        """The finger axis's angle about world z now, in the ``tcp_rotation`` convention, [0, pi)."""
        self._bind()
        y_axis = self._ik_tcp.forward(self._q_full(self._q_cmd))[:3, 1]
        return float(np.mod(np.arctan2(y_axis[1], y_axis[0]), np.pi))

    def yaw_rate_toward(self, angle_rad: float, gain_per_s: float = 1.0, max_radps: float = 0.5) -> float:
        """The camera yaw rate (rad/s, for ``follow``) that turns the fingers toward a grasp at
        ``angle_rad``: ``gain_per_s`` x the error, wrapped to [-pi/2, pi/2) (the gripper is
        symmetric), at most ``max_radps`` either way (faster, the wrist's joints exceed their
        scaled speed limits within a 10 Hz step). Turning the camera by +t about the vertical
        turns the fingers by +t."""
        error = float(np.mod(angle_rad - self.hand_yaw_rad + np.pi / 2, np.pi) - np.pi / 2)
        return float(np.clip(gain_per_s * error, -max_radps, max_radps))

    @property
    def tcp_xyz(self) -> np.ndarray:
        """The fingertip centre (TCP) in the world, metres."""
        self._bind()
        return np.asarray(self._tcp_link.entity_pose.p, dtype=np.float64)

    @property
    def opening_m(self) -> float:
        """The measured distance between the fingers."""
        self._bind()
        q = self._qpos()
        return float(q[_N_ARM] + q[_N_ARM + 1])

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
        return np.concatenate([q_arm, self._qpos()[_N_ARM:]])

    # ------------------------------------------------------------------ the physics step

    def _servo(self, q: np.ndarray, qd: np.ndarray, finger_m: float) -> None:
        """Set the PD targets (positions + velocity feed-forward) and step physics once."""
        for joint, qi, vi in zip(self._joints[:_N_ARM], q, qd):
            joint.set_drive_target(float(qi))
            joint.set_drive_velocity_target(float(vi))
        for joint in self._joints[_N_ARM:]:
            joint.set_drive_target(float(finger_m))
            joint.set_drive_velocity_target(0.0)
        before = self._qpos()
        self._env.step_physics(1)
        self._steps += 1
        # joint speeds from positions: PhysX's joint velocities of fingers pressed on an
        # object read ~0.5 m/s while the fingers do not move
        self._speeds = np.abs(self._qpos() - before) / self._sim_dt
        if self.trace is not None:
            self.trace.append((self.sim_time_s, self.camera_xyz, self.tcp_xyz))

    def _contacts(self) -> ContactReading:
        return self._monitor.read(self._env.scene.px.get_contacts(), self._sim_dt)

    def _hold(self, steps: int = 1) -> None:
        for _ in range(steps):
            self._servo(self._q_cmd, np.zeros(_N_ARM), self._finger_cmd)

    # ------------------------------------------------------------------ reaching

    def move_to_start(self, camera_xyz=None) -> None:
        """Put the camera above the bin pointing straight down, then restart the clock at 0.

        Without ``camera_xyz`` the start is (``start_xy_m`` + the seeded ``start_jitter`` draw,
        ``z_max_m``), inside the workspace. The arm gets there along a timed path (from
        the drop bin after a pick), which is not counted on the clock.
        """
        self._bind()
        if camera_xyz is None:
            if self.start_jitter == "normal":
                offset = self._rng.normal(0.0, self.start_jitter_m, size=2)
            else:
                offset = self._rng.uniform(-self.start_jitter_m, self.start_jitter_m, size=2)
            half = self.workspace_half_xy_m
            xy = np.clip(self.start_xy_m + offset, -half, half)
            target_xyz = np.array([xy[0], xy[1], self.z_max_m])
        else:
            target_xyz = np.asarray(camera_xyz, dtype=np.float64).reshape(3)
        T = np.eye(4)
        T[:3, :3] = self._home_camera_rotation
        T[:3, 3] = target_xyz
        q_now = self._qpos()
        self._q_cmd = q_now[:_N_ARM].copy()  # start from where the arm is (after a reset, a pick)
        goal = self._ik_camera.solve(T, np.concatenate([HOME_QPOS, q_now[_N_ARM:]]), max_iterations=200)
        if not goal.converged:
            raise ValueError(f"move_to_start: camera_xyz={target_xyz.tolist()} is out of the arm's reach "
                             f"({goal.reason})")
        start = self._ik_camera.forward(self._q_full(self._q_cmd))
        path, result = self._ik_camera.solve_path(
            interpolate_poses(start, T, _PATH_STEP_M, _PATH_STEP_RAD), self._q_full(self._q_cmd))
        waypoints = path[:, :_N_ARM] if result.converged else np.stack([self._q_cmd, goal.q[:_N_ARM]])
        self._finger_cmd = self._finger_limits[0, 1]  # fully open while reaching
        self._run(self._time(waypoints), watch_fixtures=False, tolerance_rad=_START_CONVERGED_RAD)
        self._steps = 0
        self._camera_ref = T

    def follow(self, velocity_xyz_mps, yaw_rate_radps: float = 0.0, dt_s: float | None = None) -> FollowResult:
        """Move the camera at ``velocity_xyz_mps`` (world, m/s) for ``dt_s`` (default the 10 Hz period).

        The camera keeps pointing straight down and turns about the vertical at
        ``yaw_rate_radps``; its commanded position is clipped to the workspace (heights
        [``z_min_m``, ``z_max_m``]). The clock advances by exactly ``dt_s``. When IK cannot
        follow (no solution, a joint limit, joint speeds over the limits) the arm holds still
        for the step and the result says why; it never jumps.
        """
        self._bind()
        dt_s = self.control_period_s if dt_s is None else float(dt_s)
        n = int(round(dt_s / self._sim_dt))
        if n < 1 or abs(n * self._sim_dt - dt_s) > 1e-9:
            raise ValueError(f"follow: dt_s must be a positive multiple of the physics step "
                             f"{self._sim_dt} s, got {dt_s}")
        v = np.asarray(velocity_xyz_mps, dtype=np.float64).reshape(3)
        if not np.all(np.isfinite(v)) or not np.isfinite(yaw_rate_radps):
            raise ValueError(f"follow: velocity_xyz_mps and yaw_rate_radps must be finite, got {v} and "
                             f"{yaw_rate_radps}")
        target = self._camera_ref.copy()
        wanted = target[:3, 3] + v * dt_s
        lo = np.array([-self.workspace_half_xy_m, -self.workspace_half_xy_m, self.z_min_m])
        hi = np.array([self.workspace_half_xy_m, self.workspace_half_xy_m, self.z_max_m])
        target[:3, 3] = np.clip(wanted, lo, hi)
        clipped = bool(np.any(np.abs(target[:3, 3] - wanted) > 1e-12))
        target[:3, :3] = rotation_z(yaw_rate_radps * dt_s) @ target[:3, :3]
        result = self._ik_camera.solve(target, self._q_full(self._q_cmd), max_iterations=20)
        dq = result.q[:_N_ARM] - self._q_cmd
        reason = result.reason
        if result.converged and np.any(np.abs(dq) > self.velocity_limits_radps * dt_s):
            reason = "velocity_limit"
        if reason != "ok":
            self._hold(n)
            return FollowResult(False, reason, self._camera_ref[:3, 3].copy(), clipped)
        q0, qd = self._q_cmd.copy(), dq / dt_s
        for i in range(1, n + 1):
            self._servo(q0 + dq * (i / n), qd, self._finger_cmd)
        self._q_cmd = result.q[:_N_ARM].copy()
        self._camera_ref = target
        return FollowResult(True, "ok", target[:3, 3].copy(), clipped)

    # ------------------------------------------------------------------ timed motions

    def _time(self, waypoints: np.ndarray, phase: str | None = None) -> TimedPath:
        """TOPP-RA timing of a joint path under the scaled Panda limits, sampled at the physics rate."""
        timed = time_joint_path(waypoints, self.velocity_limits_radps, self.acceleration_limits_radps2,
                                self._sim_dt)
        if phase is not None:
            self.timed_paths[phase] = timed
        return timed

    def _run(self, timed: TimedPath, watch_fixtures: bool = True, stop_on_objects: bool = False,
             require_convergence: bool = True, tolerance_rad: float = _CONVERGED_RAD) -> str:
        """Follow a timed joint path, then let it settle; "done", "collision", "contact" or "timeout".

        On a collision (robot vs fixtures over ``collision_force_n``) or, with
        ``stop_on_objects``, a press on an object over ``contact_stop_force_n``, the arm
        stops where it is.
        """
        watch = watch_fixtures or stop_on_objects
        settle_steps = int(round(self.settle_timeout_s / self._sim_dt))
        for k in range(1, len(timed) + settle_steps):
            if k < len(timed):
                self._servo(timed.q[k], timed.qd[k], self._finger_cmd)
            else:
                self._q_cmd = timed.q[-1].copy()
                q = self._qpos()
                if (np.max(np.abs(q[:_N_ARM] - self._q_cmd)) < tolerance_rad
                        and np.max(self._speeds[:_N_ARM]) < _STILL_RADPS):
                    return "done"
                self._hold()
            if watch:
                reading = self._contacts()
                self._peak_fixture_force_n = max(self._peak_fixture_force_n, reading.fixture_force_n)
                if watch_fixtures and reading.fixture_force_n > self.collision_force_n:
                    self._stop_here()
                    self._collided = (reading.fixture_link, reading.fixture_name)
                    return "collision"
                if stop_on_objects and reading.object_force_n > self.contact_stop_force_n:
                    self._stop_here()
                    return "contact"
        self._q_cmd = timed.q[-1].copy()
        return "timeout" if require_convergence else "done"

    def _stop_here(self) -> None:
        self._q_cmd = self._qpos()[:_N_ARM].copy()
        self._hold()

    def _move_fingers(self, target_m: float) -> None:
        """Ramp the finger targets to ``target_m``, each finger at half ``gripper_speed_mps``.

        Done once the fingers are still and either the ramp is over or they are blocked (held
        back over ``_BLOCKED_M`` by what they close on, where the target jumps to ``target_m``
        at once: when closing, the squeeze); at most the ramp time plus ``settle_timeout_s``.
        """
        rate = 0.5 * self.gripper_speed_mps * self._sim_dt
        ramp_steps = int(np.ceil(abs(target_m - self._finger_cmd) / rate))
        still = 0
        for _ in range(ramp_steps + int(round(self.settle_timeout_s / self._sim_dt))):
            self._finger_cmd += float(np.clip(target_m - self._finger_cmd, -rate, rate))
            self._hold()
            fingers = self._qpos()[_N_ARM:]
            still = still + 1 if np.max(self._speeds[_N_ARM:]) < _STILL_FINGER_MPS else 0
            blocked = np.max(np.abs(fingers - self._finger_cmd)) > _BLOCKED_M
            if still >= 3 and (abs(self._finger_cmd - target_m) < 1e-12 or blocked):
                break
        self._finger_cmd = float(target_m)
        self._hold(3)

    def _line(self, ik: DifferentialIK, T_goal: np.ndarray) -> np.ndarray | None:
        """Joint waypoints of a straight Cartesian line of ``ik``'s link from the commanded pose."""
        q = self._q_full(self._q_cmd)
        path, result = ik.solve_path(interpolate_poses(ik.forward(q), T_goal, _PATH_STEP_M, _PATH_STEP_RAD), q)
        return path[:, :_N_ARM] if result.converged else None

    # ------------------------------------------------------------------ grasping

    @staticmethod
    def tcp_rotation(angle_rad: float) -> np.ndarray:
        """TCP orientation pointing straight down with the finger axis (TCP y) at ``angle_rad`` about world z.

        The TCP's z (approach) is world -z, so its y axis is (cos a, sin a, 0) and x = y x z.
        Seen from above, turning the hand's joint 7 by +t turns the fingers by -t: the
        TCP's z points down, the opposite of the naive sign.
        """
        c, s = np.cos(angle_rad), np.sin(angle_rad)
        y = np.array([c, s, 0.0])
        z = np.array([0.0, 0.0, -1.0])
        return np.stack([np.cross(y, z), y, z], axis=1)

    def _plan_grasp(self, grasp: Grasp, surface: HeightField | None, yaw_rad: float | None = None):
        """Joint paths to the pre-grasp and down to the grasp, or None when neither yaw is reachable.

        Of the two equivalent yaws (a, a + pi: a parallel gripper is symmetric) it keeps the
        one that needs the grasp raised least to clear the walls (and ``surface``, if given),
        then the shorter motion; IK keeps joint 7 inside its limits, so at least one of them
        usually fits. Returns (pre-grasp waypoints, descent waypoints, grasp pose, metres raised).
        """
        best = None
        opening = self.opening_for(grasp)
        yaws = (grasp.angle_rad, grasp.angle_rad + np.pi) if yaw_rad is None else (float(yaw_rad),)
        for angle in yaws:
            T_grasp = np.eye(4)
            T_grasp[:3, :3] = self.tcp_rotation(angle)
            T_grasp[:3, 3] = grasp.center_xyz
            lowest = self.min_tcp_height_m
            if self.avoid_walls:
                lowest = self.lowest_tcp_height(angle, grasp.center_xyz[:2], opening, surface)
            raised = float(max(0.0, lowest - grasp.center_xyz[2]))
            T_grasp[2, 3] += raised
            T_pre = T_grasp.copy()
            T_pre[2, 3] += self.pregrasp_height_m
            q0 = self._q_full(self._q_cmd)
            to_pre, r1 = self._ik_tcp.solve_path(
                interpolate_poses(self._ik_tcp.forward(q0), T_pre, _PATH_STEP_M, _PATH_STEP_RAD), q0)
            if not r1.converged:
                continue
            down, r2 = self._ik_tcp.solve_path(
                interpolate_poses(T_pre, T_grasp, _PATH_STEP_M, _PATH_STEP_RAD), to_pre[-1])
            if not r2.converged:
                continue
            cost = (round(raised, 4), float(np.sum(np.abs(np.diff(to_pre[:, :_N_ARM], axis=0)))))
            if best is None or cost < best[0]:
                best = (cost, to_pre[:, :_N_ARM], down[:, :_N_ARM], T_grasp, raised)
        return None if best is None else best[1:]

    def choose_grasp(self, candidates: Iterable[Grasp], surface: HeightField, grasp_depth_m: float,
                     min_grip_depth_m: float) -> ExecutableChoice | None:
        """The first of ``candidates`` (best first) whose hand clears ``surface`` while the fingers
        still reach ``min_grip_depth_m`` below the grasp's surface, asked to go ``grasp_depth_m``
        below it, opened to its width + ``grasp_width_margin_m`` or, failing that, fully
        (:func:`~mvp_tasks.arm.clearance.choose_executable`); the first one outright without
        ``avoid_walls``. None without candidates."""
        if not self.avoid_walls:
            best = next(iter(candidates), None)
            return None if best is None else ExecutableChoice(best, 0, best.angle_rad, self.opening_for(best), 0.0, True)
        return choose_executable(candidates, self.hand_shape, surface, grasp_depth_m, min_grip_depth_m,
                                 self.grasp_width_margin_m, self.max_opening_m, self.min_tcp_height_m,
                                 self.wall_clearance_m, self.surface_parts)

    def opening_for(self, grasp: Grasp) -> float:
        """The finger opening for ``grasp``: its width plus ``grasp_width_margin_m``, at most ``max_opening_m``."""
        return min(grasp.width_m + self.grasp_width_margin_m, self.max_opening_m)

    def execute_grasp(self, grasp: Grasp, surface: HeightField | None = None, yaw_rad: float | None = None
                      ) -> GraspOutcome:
        """Pre-grasp, open, timed descent, close, lift, transport and release; never raises for a failure.

        ``grasp.center_xyz`` is where the TCP (fingertip centre, link ``panda_hand_tcp``)
        goes, raised to ``min_tcp_height_m`` at least and, with ``avoid_walls``, until the
        hand and the fingers at their opening clear ``surface`` (walls, floor and the observed
        surface; default: the walls and floor only); ``grasp.angle_rad`` is the finger-closing
        axis about world z; ``yaw_rad`` (``angle_rad`` or ``angle_rad + pi``) forces one of the two
        equivalent hand yaws instead of the one that needs the least raise.
        See ``GraspOutcome`` for the reasons and the times.
        """
        self._bind()
        env = self._env
        self._peak_fixture_force_n, self._collided, self._raised_m = 0.0, ("", ""), 0.0
        self.timed_paths = {}
        in_drop_bin = env.count_objects_in_drop_bin()
        if yaw_rad is not None and abs(np.sin(yaw_rad - grasp.angle_rad)) > 1e-6:
            raise ValueError(f"execute_grasp: yaw_rad must be the grasp's angle {grasp.angle_rad} or that + pi, "
                             f"got {yaw_rad}")
        plan = self._plan_grasp(grasp, surface, yaw_rad)
        if plan is None:
            return self._outcome("unreachable", detail="no IK path to the pre-grasp or the grasp", phase="plan")
        to_pre, down, T_grasp, self._raised_m = plan
        try:
            timed_pre, timed_down = self._time(to_pre, "pregrasp"), self._time(down, "descent")
        except RuntimeError as error:  # toppra found no timing: no way there
            return self._outcome("unreachable", detail=str(error), phase="plan")

        status = self._run(timed_pre)
        if status != "done":
            return self._abandon(status, "pregrasp")
        self._move_fingers(self.opening_for(grasp) / 2)
        status = self._run(timed_down, stop_on_objects=True, require_convergence=False)
        if status == "collision":
            return self._abandon(status, "descent")
        finger_angle = self.finger_angle_rad  # measured while the fingers are still open
        self._move_fingers(_FINGER_SQUEEZE_TARGET_M)
        closed_s, opening = self.sim_time_s, self.opening_m
        pinched = self._contacts().pinched_objects
        held = min(pinched) if pinched and opening > 1e-3 else None
        closed = dict(opening_m=opening, finger_angle_rad=finger_angle)

        lift = self._ik_tcp.forward(self._q_full(self._q_cmd))
        lift[2, 3] = max(self.lift_height_m, lift[2, 3])
        status = self._move_line(lift, "lift")
        if held is None:
            return self._outcome("missed", closed_s, "nothing between the fingers", phase="close", **closed)
        if status != "done":
            return self._outcome(status, closed_s, f"{status} in the lift", phase="lift", object_index=held, **closed)
        status = self._transport(lift, np.asarray(env.DROP_BIN_CENTER_XY, dtype=np.float64))
        if status != "done":
            return self._outcome(status, closed_s, f"{status} in the transport", phase="transport",
                                 object_index=held, **closed)
        over_drop_bin = self._ik_tcp.forward(self._q_full(self._q_cmd))
        if over_drop_bin[2, 3] > self.release_height_m:
            over_drop_bin[2, 3] = self.release_height_m
            if self._move_line(over_drop_bin, "lower") == "collision":
                return self._outcome("collision", closed_s, "collision lowering into the drop bin", phase="release",
                                     object_index=held, **closed)
        still_held = held in self._contacts().pinched_objects
        self._move_fingers(self._finger_limits[0, 1])
        for _ in range(int(round(self.settle_timeout_s / self._sim_dt)) // 5):
            if env.count_objects_in_drop_bin() > in_drop_bin and self._object_resting(held):
                break
            self._hold(5)
        reason = "success" if env.count_objects_in_drop_bin() > in_drop_bin else "dropped"
        detail = "" if reason == "success" else (
            "the drop bin did not gain it: " + ("it left the drop bin after the release" if still_held
                                                else "it slipped out before the release"))
        return self._outcome(reason, closed_s, detail, phase="release" if still_held else "transport",
                             object_index=held, **closed)

    def _outcome(self, reason: str, closed_s: float | None = None, detail: str = "", phase: str = "",
                 **fields) -> GraspOutcome:
        closed_s = self.sim_time_s if closed_s is None else closed_s
        if self._raised_m > 0:
            detail = f"{detail}; " * bool(detail) + f"raised {self._raised_m * 100:.1f} cm to clear the bin"
        link, fixture = self._collided if reason == "collision" else ("", "")
        return GraspOutcome(reason, closed_s, self.sim_time_s - closed_s, depth_raised_m=self._raised_m,
                            peak_fixture_force_n=self._peak_fixture_force_n, detail=detail, phase=phase,
                            struck_link=link, struck_fixture=fixture, **fields)

    def _move_line(self, T_goal: np.ndarray, phase: str) -> str:
        """A timed straight line of the TCP to ``T_goal``: "done", "collision", "timeout" or "unreachable"."""
        waypoints = self._line(self._ik_tcp, T_goal)
        if waypoints is None:
            return "unreachable"
        return self._run(self._time(waypoints, phase))

    def _transport(self, T_from: np.ndarray, xy: np.ndarray) -> str:
        """A timed straight line of the TCP over ``xy`` at the same height.

        The hand turns with the arm's base (joint 1) so that joint 7 need not make up for it and
        run into its limit; if that is out of reach, the hand keeps its yaw.
        """
        base = self._ik_tcp.base_to_world[:2, 3]
        turn = np.arctan2(*(xy - base)[::-1]) - np.arctan2(*(T_from[:2, 3] - base)[::-1])
        status = "unreachable"
        for yaw in (turn, 0.0):
            T = T_from.copy()
            T[:2, 3] = xy
            T[:3, :3] = rotation_z(yaw) @ T_from[:3, :3]
            status = self._move_line(T, "transport")
            if status != "unreachable":
                break
        return status

    def _object_resting(self, index: int) -> bool:
        velocity = self._env.objects[index].linear_velocity[0].cpu().numpy()
        return bool(np.linalg.norm(velocity) < 0.02)

    def _abandon(self, status: str, phase: str) -> GraspOutcome:
        """End the attempt after a collision or a timeout in ``phase`` where it stands, then back off straight up."""
        stopped_s = self.sim_time_s
        link = self._collided[0] if status == "collision" else ""
        detail = f"{status} in the {phase}" + (f" ({link})" if link else "")
        up = self._ik_tcp.forward(self._q_full(self._q_cmd))
        up[2, 3] = max(self.lift_height_m, up[2, 3])
        waypoints = self._line(self._ik_tcp, up)
        if waypoints is not None:
            self._run(self._time(waypoints, "retreat"), watch_fixtures=False, require_convergence=False)
        return self._outcome(status, stopped_s, detail, phase=phase)
