"""The Panda with a wrist-mounted RealSense, as in Morrison et al. 2019 (Fig. 1).

ManiSkill's ``panda_v3`` model already carries a camera link on the hand. This agent loads
a derived URDF that renders fast on a CPU rasteriser (lavapipe), where the detailed meshes
dominate the render time of a depth frame: the camera's visual, a 400k-triangle scan,
becomes a box of its size, and the arm links, hand and fingers use their low-poly collision
meshes as visuals (the wrist camera sees only the fingertips, at the bottom edge of the
frame, outside the GG-CNN crop).
"""

from __future__ import annotations

import hashlib
import os
import re
from pathlib import Path

import numpy as np
from mani_skill import PACKAGE_ASSET_DIR
from mani_skill.agents.registration import register_agent
from mani_skill.agents.robots.panda.panda import Panda

from mvp_tasks.objects.model import default_cache_dir

_SOURCE_URDF = Path(PACKAGE_ASSET_DIR) / "robots" / "panda" / "panda_v3.urdf"
_ARM_VISUAL = re.compile(r'filename="franka_description/meshes/visual/(link\d|hand|finger)\.glb"')
_RELATIVE = re.compile(r'filename="(?!/)([^"]+)"')
# The camera's visual is a 21 MB scan of a D415 (~400k triangles): a box of its size stands in.
_CAMERA_VISUAL = re.compile(r'<visual>\s*<origin[^>]*/>\s*<geometry>\s*'
                            r'<mesh filename="realsense2_description/meshes/d415.stl"/>'
                            r'\s*</geometry>')
_CAMERA_BOX = ('<visual><origin rpy="0 0 0" xyz="-0.0125 -0.02 0"/>'
               '<geometry><box size="0.02005 0.099 0.023"/></geometry>')


def lite_panda_urdf(cache_dir: Path | None = None) -> Path:
    """Write (once) panda_v3.urdf with low-poly arm visuals and absolute mesh paths."""
    text = _SOURCE_URDF.read_text()
    text, n = _CAMERA_VISUAL.subn(_CAMERA_BOX, text)
    if n != 1:
        raise RuntimeError(f"{_SOURCE_URDF}: expected one D415 visual to replace, found {n}")
    text = _ARM_VISUAL.sub(r'filename="franka_description/meshes/collision/\1.stl"', text)
    root = _SOURCE_URDF.parent
    text = _RELATIVE.sub(lambda m: f'filename="{root / m.group(1)}"', text)
    digest = hashlib.sha256(text.encode()).hexdigest()[:12]
    path = Path(cache_dir or default_cache_dir()) / "robots" / f"panda_v3_lite_{digest}.urdf"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_text(text)
        tmp.replace(path)
    return path


#: The arm's home pose (7 joint angles, rad): the wrist camera 0.5 m above the bin centre, looking straight down.
#: Found once with the articulation's pinocchio IK (tests/sim/test_world.py checks it).
#: The camera's x axis (image right) then points along world -y, its y axis (down) along -x.
HOME_QPOS = np.array([-0.0623, -0.2754, 0.0178, -2.0998, 0.0050, 1.8245, 0.7390])


@register_agent()
class PandaD435(Panda):
    """Panda + wrist camera link (``camera_link``: x forward along the gripper's approach)."""

    uid = "panda_d435"
    camera_link_name = "camera_link"

    def __init__(self, *args, **kwargs):
        self.urdf_path = str(lite_panda_urdf())
        super().__init__(*args, **kwargs)
