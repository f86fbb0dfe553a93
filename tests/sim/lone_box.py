"""The lone box of the execution and push tests: one household box, turned square to the bin's walls."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

BOX_SEED = 23  # household_box_001: 5.8 x 4.8 x 3.4 cm


def box_vertices(base) -> np.ndarray:
    """The lone object's mesh vertices in the world, as it lies now."""
    pose = base.object_poses()[0]
    return base.object_models[0].visual.vertices @ Rotation.from_quat(pose[[4, 5, 6, 3]]).as_matrix().T + pose[:3]


def squared_box(env) -> np.ndarray:
    """Reset to the lone box and turn it about the vertical, as it lies, until its sides line up with
    the walls (the smallest box around it); returns its pose [x, y, z, qw, qx, qy, qz]."""
    base = env.unwrapped
    env.reset(seed=BOX_SEED)
    assert base.object_models[0].name.startswith("household_box")
    pose = base.object_poses()[0]
    v = box_vertices(base)[:, :2] - pose[:2]
    turns = np.radians(np.arange(0.0, 90.0, 0.5))
    areas = [np.prod(np.ptp(v @ Rotation.from_euler("z", t).as_matrix()[:2, :2].T, axis=0)) for t in turns]
    turned = Rotation.from_euler("z", turns[int(np.argmin(areas))]) * Rotation.from_quat(pose[[4, 5, 6, 3]])
    pose[3:] = np.roll(turned.as_quat(), 1)
    base._set_pose(base.objects[0], list(pose[:3]), list(pose[3:]))
    return pose
