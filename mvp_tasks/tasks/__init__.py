"""ManiSkill tasks of mvp_tasks. Importing this registers ClutterBin-v1."""

from mvp_tasks.tasks.clutter_bin import ClutterBinEnv, make_env
from mvp_tasks.tasks.robot import HOME_QPOS
from mvp_tasks.tasks.wrist_camera import read_wrist_frame, render_overview

__all__ = ["HOME_QPOS", "ClutterBinEnv", "make_env", "read_wrist_frame", "render_overview"]
