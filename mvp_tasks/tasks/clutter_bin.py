"""ClutterBin-v1: a Panda with a wrist depth camera above a bin of cluttered objects."""

from __future__ import annotations

import numpy as np
import sapien
import torch
from mani_skill.envs.sapien_env import BaseEnv
from mani_skill.sensors.camera import CameraConfig
from mani_skill.utils import sapien_utils
from mani_skill.utils.registration import register_env
from mani_skill.utils.structs.pose import Pose
from mani_skill.utils.structs.types import SceneConfig, SimConfig

from mvp_tasks.fates import BinFootprint, Fate, carried_objects, classify_fates, classify_lie
from mvp_tasks.objects.model import ObjectModel
from mvp_tasks.objects.procedural import ProceduralObjectSet
from mvp_tasks.perception.train.solids import pose_matrix
from mvp_tasks.sensors.camera import WristFrame
from mvp_tasks.sensors.depth import D435Depth, IdealDepth
from mvp_tasks.tasks.looks import material_codes, render_material
from mvp_tasks.tasks.robot import HOME_QPOS, PandaD435
from mvp_tasks.tasks.settling import PileReport, PileSettling
from mvp_tasks.tasks.wrist_camera import WRIST_SHADERS, depth_shader_config, read_wrist_frame
from mvp_tasks.validation import check_below, check_choice, check_in_range, check_int

#: The tallest drop-bin wall the transport clears: at the 25 cm lift an object up to 12 cm long,
#: held 1 cm below its top, hangs down to 14 cm.
MAX_DROP_BIN_WALL_HEIGHT_M = 0.13


@register_env("ClutterBin-v1", max_episode_steps=100_000)
class ClutterBinEnv(PileSettling, BaseEnv):
    """**Task description:** Multi-View Picking (Morrison, Corke, Leitner, ICRA 2019). A Panda
    with a wrist-mounted D435-like depth camera reaches into a 30 x 30 cm bin holding a pile
    of ``num_objects`` objects and picks them one at a time into a drop bin beside it.

    **Frame:** world z up, origin at the centre of the bin floor.

    **Randomisations (all from the reset seed):** which objects form the pile (drawn from the
    object set: ``num_adversarial`` adversarial, the rest household); their drop poses
    (random orientation, xy over the bin, dropped in waves of ``wave_size``); the sensor's
    noise stream. Settling is simulated deterministically: objects that leave the bin are
    dropped again over the emptiest part of the pile up to ``max_respawns`` times, then removed
    (parked off-stage) and listed in ``pile_report``.

    **Drop bin:** beside the pick bin, 24 cm inside, its walls ``drop_bin_wall_height_m`` tall
    (10 cm: the 5 cm of the pick bin let round objects roll off the growing heap and out, and the
    releases knock delivered objects over them).

    **Success (per pick):** the object the hand held lies in the drop bin after the release
    (``is_in_drop_bin``): the paper's "transported to the second bin", which its scales weighed;
    by the object, so an object the release knocks out of the drop bin does not cancel it.

    **Observations:** none are rendered by ``step``; ``read_wrist_frame(env)`` renders depth
    only when it is asked for.
    """

    SUPPORTED_ROBOTS = ["panda_d435"]
    agent: PandaD435

    BIN_INNER_M = 0.30
    BIN_WALL_HEIGHT_M = 0.05
    BIN_WALL_THICKNESS_M = 0.01
    DROP_BIN_CENTER_XY = (0.0, 0.42)
    DROP_BIN_INNER_M = 0.24
    ROBOT_BASE_XYZ = (-0.52, 0.0, 0.0)
    OBJECT_STATIC_FRICTION = 1.0
    OBJECT_DYNAMIC_FRICTION = 0.8
    MAX_DEPENETRATION_VELOCITY_MPS = 0.5
    GRASP_DEPENETRATION_VELOCITY_MPS = 10.0
    PARK_XYZ = (3.0, 3.0, -0.2)

    def __init__(self, *args, robot_uids="panda_d435", num_objects: int = 20, num_adversarial: int | None = None,
                 object_set=None, sensor: IdealDepth | None = None, wave_size: int = 4, max_respawns: int = 5,
                 wrist_shader: str = "depth", drop_bin_wall_height_m: float = 0.10, **kwargs):
        num_objects = check_int("task.num_objects", num_objects, 0, 60)
        num_adversarial = num_objects // 2 if num_adversarial is None else num_adversarial
        num_adversarial = check_int("task.num_adversarial", num_adversarial, 0)
        check_below("task.num_adversarial", num_adversarial, "task.num_objects", num_objects, inclusive=True)
        wave_size = check_int("task.wave_size", wave_size, 1)
        max_respawns = check_int("task.max_respawns", max_respawns, 0)
        self.num_objects = num_objects
        self.num_adversarial = num_adversarial
        self.object_set = object_set if object_set is not None else ProceduralObjectSet()
        self.sensor = sensor if sensor is not None else D435Depth()
        self.wave_size = wave_size
        self.max_respawns = max_respawns
        self.wrist_shader = check_choice("task.wrist_shader", wrist_shader, WRIST_SHADERS)
        self.drop_bin_wall_height_m = check_in_range("task.drop_bin_wall_height_m", drop_bin_wall_height_m, 0.0,
                                                     MAX_DROP_BIN_WALL_HEIGHT_M, "m", low_open=True)
        self.objects: list = []
        self.object_models: list[ObjectModel] = []
        self.pile_report: PileReport | None = None
        self._robot_link_names: frozenset[str] | None = None
        #: per render segmentation id, the material code of what it shows (``objects.materials``)
        self.material_codes = np.zeros(1, np.uint8)
        kwargs.setdefault("obs_mode", "none")
        kwargs.setdefault("reward_mode", "none")
        kwargs.setdefault("sim_backend", "physx_cpu")
        kwargs.setdefault("render_backend", "cpu")
        kwargs.setdefault("reconfiguration_freq", 1)  # a new pile at every reset
        super().__init__(*args, robot_uids=robot_uids, **kwargs)

    # ------------------------------------------------------------------ configuration

    @property
    def _default_sim_config(self):
        return SimConfig(sim_freq=100, control_freq=20,
                         scene_config=SceneConfig(contact_offset=0.004, solver_position_iterations=20,
                                                  bounce_threshold=0.5))

    @property
    def _default_sensor_configs(self):
        s = self.sensor
        shader = ({"shader_config": depth_shader_config()} if self.wrist_shader == "depth"
                  else {"shader_pack": "minimal"})
        return [CameraConfig("wrist_camera", pose=sapien.Pose(), width=s.width, height=s.height, fov=s.fov_y_rad,
                             near=0.01, far=10.0, mount=self.agent.robot.links_map[PandaD435.camera_link_name],
                             **shader)]

    @property
    def _default_human_render_camera_configs(self):
        pose = sapien_utils.look_at(eye=[0.45, -0.55, 0.75], target=[-0.05, 0.1, 0.05])
        return CameraConfig("overview", pose, 640, 480, np.deg2rad(55), 0.01, 10.0, shader_pack="minimal")

    def _load_agent(self, options: dict):
        super()._load_agent(options, sapien.Pose(p=list(self.ROBOT_BASE_XYZ)))

    # ------------------------------------------------------------------ scene

    def _build_box(self, name, half_size, xyz, color, material):
        builder = self.scene.create_actor_builder()
        builder.add_box_collision(half_size=half_size, material=material)
        builder.add_box_visual(half_size=half_size, material=sapien.render.RenderMaterial(base_color=color))
        builder.initial_pose = sapien.Pose(p=list(xyz))
        return builder.build_static(name=name)

    def _build_bin(self, prefix, center_xy, inner_m, wall_height_m, color):
        material = sapien.physx.PhysxMaterial(0.5, 0.4, 0.0)
        t, h, half = self.BIN_WALL_THICKNESS_M, wall_height_m, inner_m / 2
        cx, cy = center_xy
        self._build_box(f"{prefix}_floor", [half + t, half + t, t / 2], (cx, cy, -t / 2), color, material)
        for i, (dx, dy, hx, hy) in enumerate([(half + t / 2, 0, t / 2, half + t), (-half - t / 2, 0, t / 2, half + t),
                                               (0, half + t / 2, half, t / 2), (0, -half - t / 2, half, t / 2)]):
            self._build_box(f"{prefix}_wall{i}", [hx, hy, h / 2], (cx + dx, cy + dy, h / 2), color, material)

    def _load_scene(self, options: dict):
        ground = self.scene.create_actor_builder()
        ground.initial_pose = sapien.Pose()
        ground.add_plane_collision(sapien.Pose(p=[0, 0, -self.BIN_WALL_THICKNESS_M], q=[0.7071068, 0, -0.7071068, 0]))
        ground.add_box_visual(sapien.Pose(p=[0, 0, -self.BIN_WALL_THICKNESS_M - 0.005]), half_size=[2, 2, 0.005],
                              material=sapien.render.RenderMaterial(base_color=[0.35, 0.35, 0.38, 1]))
        ground.build_static(name="ground")
        self._build_bin("bin", (0.0, 0.0), self.BIN_INNER_M, self.BIN_WALL_HEIGHT_M, [0.55, 0.45, 0.35, 1])
        self._build_bin("drop_bin", self.DROP_BIN_CENTER_XY, self.DROP_BIN_INNER_M, self.drop_bin_wall_height_m,
                        [0.3, 0.45, 0.6, 1])

        seed = int(self._episode_seed[0])
        rng = np.random.default_rng([seed, 0])
        self.object_models = self.object_set.sample(rng, self.num_adversarial, self.num_objects - self.num_adversarial)
        material = sapien.physx.PhysxMaterial(self.OBJECT_STATIC_FRICTION, self.OBJECT_DYNAMIC_FRICTION, 0.0)
        self.objects = []
        for i, model in enumerate(self.object_models):
            visual_path, part_paths = model.files()
            builder = self.scene.create_actor_builder()
            for part in part_paths:
                builder.add_convex_collision_from_file(str(part), material=material, density=model.density_kg_m3)
            builder.add_visual_from_file(str(visual_path), material=render_material(model))
            builder.initial_pose = sapien.Pose(p=self._park_xyz(i))
            actor = builder.build(name=f"obj{i:02d}_{model.name}")
            for body in actor._bodies:
                body.max_depenetration_velocity = self.MAX_DEPENETRATION_VELOCITY_MPS
            self.objects.append(actor)
        self.material_codes = material_codes(self.objects, self.object_models)

    def _park_xyz(self, i: int) -> list[float]:
        x, y, z = self.PARK_XYZ
        return [x + 0.25 * (i % 8), y + 0.25 * (i // 8), z]

    # ------------------------------------------------------------------ episode

    def _initialize_episode(self, env_idx: torch.Tensor, options: dict):
        qpos = self.agent.keyframes["rest"].qpos.copy()
        qpos[:7] = HOME_QPOS
        self.agent.reset(qpos)
        # hold the arm where it is while the pile settles (the controller is reset only afterwards)
        robot = self.agent.robot
        robot.set_joint_drive_targets(torch.as_tensor(qpos, dtype=torch.float32)[None],
                                      joints=robot.get_active_joints())
        self.sensor.reseed(int(self._episode_seed[0]))
        self._set_depenetration_velocity(self.MAX_DEPENETRATION_VELOCITY_MPS)
        self._settle_pile(np.random.default_rng([int(self._episode_seed[0]), 1]))
        # The low cap only tames the drop of the pile; left on, it lets the gripper's fingers
        # sink centimetres into an object they squeeze (PhysX cannot push them out fast enough).
        self._set_depenetration_velocity(self.GRASP_DEPENETRATION_VELOCITY_MPS)
        self.physics_steps = 0

    def _set_depenetration_velocity(self, mps: float) -> None:
        for actor in self.objects:
            for body in actor._bodies:
                body.max_depenetration_velocity = mps

    def _set_pose(self, actor, xyz, quat_wxyz):
        actor.set_pose(Pose.create_from_pq(torch.tensor(xyz, dtype=torch.float32)[None],
                                           torch.tensor(quat_wxyz, dtype=torch.float32)[None]))
        actor.set_linear_velocity(torch.zeros(1, 3))
        actor.set_angular_velocity(torch.zeros(1, 3))

    def _positions(self) -> np.ndarray:
        return np.stack([a.pose.p[0].cpu().numpy() for a in self.objects]) if self.objects else np.zeros((0, 3))

    def _step_physics(self, n: int) -> None:
        for _ in range(n):
            self.scene.step()

    @property
    def pick_bin(self) -> BinFootprint:
        """The pick bin's inside and walls."""
        return BinFootprint((0.0, 0.0), self.BIN_INNER_M, self.BIN_WALL_THICKNESS_M, self.BIN_WALL_HEIGHT_M)

    @property
    def drop_bin(self) -> BinFootprint:
        """The drop bin's inside and walls."""
        return BinFootprint(self.DROP_BIN_CENTER_XY, self.DROP_BIN_INNER_M, self.BIN_WALL_THICKNESS_M,
                            self.drop_bin_wall_height_m)

    def _in_bin_mask(self, positions: np.ndarray | None = None) -> np.ndarray:
        """(N,) bool: the objects inside the pick bin."""
        return self.pick_bin.holds(self._positions() if positions is None else positions)

    @property
    def sim_time_s(self) -> float:
        """Simulated seconds since the pile settled: control steps plus physics-only steps."""
        return float(self.elapsed_steps[0]) / self.control_freq + self.physics_steps / self.sim_freq

    def step_physics(self, n: int) -> None:
        """Advance physics ``n`` sim steps without a controller update (counted in sim_time_s)."""
        self._step_physics(n)
        self.physics_steps += n

    def count_objects_in_bin(self) -> int:
        """Objects resting inside the pick bin."""
        return int(self._in_bin_mask().sum())

    def count_objects_in_drop_bin(self) -> int:
        """Objects inside the drop bin."""
        return int(self.drop_bin.holds(self._positions()).sum())

    def is_in_drop_bin(self, index: int) -> bool:
        """Whether object ``index`` lies inside the drop bin."""
        return bool(self.drop_bin.holds(self._positions()[index])[0])

    @property
    def object_count(self) -> int:
        """Objects in the pile, wherever they are."""
        return len(self.objects)

    def object_name(self, index: int) -> str:
        """The name of object ``index`` of the pile (its kind and number)."""
        return self.objects[index].name

    def _object_by_entity_name(self) -> dict[str, int]:
        return {actor._objs[0].name: i for i, actor in enumerate(self.objects)}

    def _object_contacts(self) -> tuple[set[int], dict[int, set]]:
        """The objects a robot link touches, and what else each object touches (other objects by
        index, anything else, the bins and the ground, as ``None``)."""
        if self._robot_link_names is None:
            self._robot_link_names = frozenset(link.entity.name for link in self.agent.robot._objs[0].get_links())
        objects = self._object_by_entity_name()
        on_robot: set[int] = set()
        others: dict[int, set] = {}
        for contact in self.scene.px.get_contacts():
            a, b = (body.entity.name for body in contact.bodies)
            for this, that in ((a, b), (b, a)):
                if this not in objects:
                    continue
                if that in self._robot_link_names:
                    on_robot.add(objects[this])
                else:
                    others.setdefault(objects[this], set()).add(objects.get(that))
        return on_robot, others

    def objects_on_robot(self) -> frozenset[int]:
        """The indices of the objects a robot link touches now."""
        return frozenset(self._object_contacts()[0])

    def objects_carried_by_robot(self) -> frozenset[int]:
        """The objects the robot alone holds up now (``fates.carried_objects``): a group of objects
        touching one another, one of them a robot link, none the bins or the ground. An object the
        fingers only brush as it lies in the pile is not among them."""
        return carried_objects(*self._object_contacts())

    def object_fates(self) -> dict[str, str]:
        """Where each object of the pile is now (``fates.Fate``), by name; objects removed while the
        pile settled are left out."""
        fates = classify_fates(self._positions(), self.objects_on_robot(), self.pick_bin, self.drop_bin,
                               park_x_m=self.PARK_XYZ[0] - 0.5)
        return {self.object_name(i): str(f) for i, f in enumerate(fates) if f is not Fate.REMOVED}

    def object_materials(self) -> dict[str, str]:
        """Each object's material (``objects.model.MATERIALS``), by name."""
        return {self.object_name(i): model.material for i, model in enumerate(self.object_models)}

    def object_lies(self) -> dict[str, str]:
        """How each object in the pick bin lies now (``fates.Lie``), by name."""
        poses, inside = self.object_poses().astype(np.float64), np.flatnonzero(self._in_bin_mask())
        bounds = {}
        for i in inside:
            world = self.object_models[i].visual.vertices @ pose_matrix(poses[i])[:3, :3].T + poses[i, :3]
            bounds[int(i)] = (world.min(axis=0), world.max(axis=0))
        names = self._object_by_entity_name()
        beneath = set()
        for contact in self.scene.px.get_contacts():
            a, b = (names.get(body.entity.name) for body in contact.bodies)
            if a in bounds and b in bounds:
                lower, upper = sorted((a, b), key=lambda k: bounds[k][0][2])
                if bounds[upper][0][2] > bounds[lower][0][2] + 0.005:
                    beneath.add(lower)
        return {self.object_name(i): str(classify_lie(lo, hi, self.pick_bin, i in beneath))
                for i, (lo, hi) in bounds.items()}

    def read_wrist_frame(self) -> WristFrame:
        """The wrist camera's depth frame now (``tasks.wrist_camera.read_wrist_frame``)."""
        return read_wrist_frame(self)

    def object_poses(self) -> np.ndarray:
        """(N, 7) poses [x, y, z, qw, qx, qy, qz] of the pile's objects."""
        return np.stack([a.pose.raw_pose[0].cpu().numpy() for a in self.objects]) if self.objects else np.zeros((0, 7))

    def evaluate(self):
        """ManiSkill's success / fail flags, (num_envs,) bool tensors: success when no object is
        left in the pick bin, fail when an object lies outside both bins (it escaped); with the
        counts behind them."""
        in_bin, delivered = self.count_objects_in_bin(), self.count_objects_in_drop_bin()
        escaped = len(self.objects) - in_bin - delivered
        flags = {"success": in_bin == 0, "fail": escaped > 0}
        out = {k: torch.full((self.num_envs,), v, dtype=torch.bool, device=self.device) for k, v in flags.items()}
        out.update({k: torch.full((self.num_envs,), v, dtype=torch.int32, device=self.device)
                    for k, v in (("objects_in_bin", in_bin), ("objects_delivered", delivered),
                                 ("objects_escaped", escaped))})
        return out

    def _get_obs_extra(self, info: dict):
        return {}


def make_env(env_id: str = "ClutterBin-v1", object_set=None, sensor=None, **task_kwargs):
    """Create the task (the Hydra ``task`` group's target); object set and sensor come from their groups."""
    import gymnasium as gym

    return gym.make(env_id, object_set=object_set, sensor=sensor, **task_kwargs)
