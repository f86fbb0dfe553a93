"""How an object's material (``objects.model.MATERIALS``) is rendered, and which material each
pixel of the wrist camera's segmentation shows. Visual only: physics ignores the material."""

from __future__ import annotations

import numpy as np
import sapien

from mvp_tasks.objects.model import MATERIALS, ObjectModel

#: The colour each challenging material renders in (the overview camera and the figures; the
#: depth shader does not shade). Transparent keeps an alpha above 0: the depth shader discards
#: only fully transparent fragments, and the sensor model needs the object's pixels.
_LOOKS = {"black": dict(base_color=[0.03, 0.03, 0.03, 1.0], roughness=0.6),
          "transparent": dict(base_color=[0.75, 0.85, 0.95, 0.3], roughness=0.05, transmission=0.9),
          "specular": dict(base_color=[0.8, 0.8, 0.82, 1.0], metallic=1.0, roughness=0.1)}


def render_material(model: ObjectModel) -> sapien.render.RenderMaterial:
    """The render material of ``model``: its own colour when matte."""
    material = sapien.render.RenderMaterial(base_color=list(model.color_rgba))
    for name, value in _LOOKS.get(model.material, {}).items():
        setattr(material, name, value)
    return material


def material_codes(actors, models: list[ObjectModel]) -> np.ndarray:
    """(max segmentation id + 1,) uint8: the material code (``MATERIALS`` index) of each object's
    segmentation id, 0 (matte) for everything else (bins, floor, robot)."""
    ids = [int(actor.per_scene_id[0]) for actor in actors]
    codes = np.zeros(max(ids, default=0) + 1, np.uint8)
    for i, model in zip(ids, models):
        codes[i] = MATERIALS.index(model.material)
    return codes
