"""The wrist camera's frames: its shader pack, its depth through the sensor model, its pose; and
the overview camera's picture."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import sapien
from mani_skill.render.shaders import ShaderConfig

from mvp_tasks.sensors.camera import WristFrame
from mvp_tasks.sensors.materials import PixelSurfaces

# OpenCV optical frame (x right, y down, z forward) from SAPIEN's OpenGL one (x right, y up, z back).
_GL_TO_CV = np.diag([1.0, -1.0, -1.0, 1.0])

#: The wrist camera's shader packs: SAPIEN's "minimal" (colour, position, segmentation) or this
#: package's "depth" (position and segmentation only, computed as "minimal" computes them).
WRIST_SHADERS = ("minimal", "depth")
_DEPTH_SHADER_DIR = Path(__file__).resolve().parents[1] / "sensors" / "shaders" / "depth"


def depth_shader_config() -> ShaderConfig:
    """ManiSkill's shader config of the depth-only pack: one PositionSegmentation texture in int16
    millimetres, as the "minimal" pack writes it."""
    sapien.render.set_picture_format("PositionSegmentation", "r16g16b16a16sint")
    return ShaderConfig(shader_pack=str(_DEPTH_SHADER_DIR),
                        texture_names={"PositionSegmentation": ["position", "depth", "segmentation"]},
                        texture_transforms={"PositionSegmentation": lambda data: {
                            "position": data[..., :3], "depth": -data[..., [2]], "segmentation": data[..., [3]]}})


def read_wrist_frame(env) -> WristFrame:
    """Render the wrist camera's depth now and pass it through the env's sensor model."""
    base = env.unwrapped
    base.scene.update_render(update_sensors=True, update_human_render_cameras=False)
    base.scene.sensors["wrist_camera"].capture()
    camera = _sapien_camera(env)
    # The minimal shader's position texture is int16 millimetres in the OpenGL camera frame.
    picture = camera.get_picture("PositionSegmentation")
    depth_mm = -picture[..., 2].astype(np.float32)
    depth_m = np.where(depth_mm > 0, depth_mm / 1000.0, np.nan)
    K, pose = camera.get_intrinsic_matrix().astype(np.float64), _optical_pose(camera)
    surfaces = pixel_surfaces(picture, base.material_codes, K, pose) if base.material_codes.any() else None
    depth = base.sensor.apply(depth_m, surfaces)
    return WristFrame(depth_m=depth, K=K, cam_to_world=pose, sim_time_s=base.sim_time_s)


def pixel_surfaces(picture: np.ndarray, codes: np.ndarray, K: np.ndarray, cam_to_world: np.ndarray) -> PixelSurfaces:
    """The material of each pixel of a PositionSegmentation picture (``sensors.materials``), from
    the segmentation's object ids (``codes``: ``ClutterBinEnv.material_codes``)."""
    segmentation = picture[..., 3]
    known = (segmentation >= 0) & (segmentation < len(codes))  # ids beyond the objects' show no object: matte
    return PixelSurfaces(np.where(known, codes[np.clip(segmentation, 0, len(codes) - 1)], 0).astype(np.uint8),
                         K, cam_to_world)


def wrist_camera_pose(env) -> np.ndarray:
    """The wrist camera's 4 x 4 pose in the world, OpenCV optical frame (z forward, x right, y down)."""
    return _optical_pose(_sapien_camera(env))


def _optical_pose(camera: sapien.render.RenderCameraComponent) -> np.ndarray:
    return camera.get_model_matrix().astype(np.float64) @ _GL_TO_CV


def _sapien_camera(env) -> sapien.render.RenderCameraComponent:
    """The SAPIEN camera behind ManiSkill's wrist camera (one scene, simulated on the CPU).
    Read directly, its pictures and matrices come as numpy arrays, without the torch tensor
    ManiSkill's wrapper copies each of them into first."""
    return env.unwrapped.scene.sensors["wrist_camera"].camera._render_cameras[0]


def render_overview(env) -> np.ndarray:
    """An RGB (H, W, 3) uint8 picture of the whole scene from the fixed overview camera."""
    base = env.unwrapped
    base.scene.update_render(update_sensors=False, update_human_render_cameras=True)
    camera = base.scene.human_render_cameras["overview"]
    camera.capture()
    rgb = camera.get_obs(rgb=True, depth=False, position=False, segmentation=False)["rgb"]
    return rgb[0].cpu().numpy().astype(np.uint8)
