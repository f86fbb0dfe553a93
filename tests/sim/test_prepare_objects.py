"""Preparing mesh folders: bad meshes reported by name, good ones cached, piles decomposing only what they draw."""

from __future__ import annotations

import importlib.util
import logging
from pathlib import Path

import coacd
import numpy as np
import pytest
import trimesh

from mvp_tasks.objects.mesh_dir import MeshDirObjectSet

ROOT = Path(__file__).resolve().parents[2]
FAST = {"threshold": 0.1, "max_convex_hull": 8, "resolution": 500, "preprocess_resolution": 20}


def _prepare_main():
    spec = importlib.util.spec_from_file_location("prepare_objects_script", ROOT / "scripts" / "prepare_objects.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.main


def _torus(path: Path, major: float) -> None:
    trimesh.creation.torus(major_radius=major, minor_radius=0.01, major_sections=24,
                           minor_sections=12).export(path)


def test_a_folder_is_prepared_and_its_bad_meshes_named(tmp_path, capsys, monkeypatch):
    folder = tmp_path / "meshes"
    folder.mkdir()
    _torus(folder / "torus.obj", 0.03)
    (folder / "empty.obj").write_text("# no geometry\n")
    flat = np.array([[0, 0, 0], [0.05, 0, 0], [0.05, 0.05, 0], [0, 0.05, 0], [0.025, 0.025, 0]])
    trimesh.Trimesh(flat, [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]], process=False).export(folder / "flat.obj")
    cache = tmp_path / "cache"
    main = _prepare_main()
    knobs = ",".join(f"{k}:{v}" for k, v in FAST.items())
    args = [f"folders=[{folder}]", f"cache_dir={cache}", "jobs=2", f"decomposition={{{knobs}}}"]
    assert main(args) == 0
    out = capsys.readouterr()
    assert "1 of 3 meshes prepared" in out.out and "2 bad: " in out.out
    assert "empty.obj" in out.out and "flat.obj" in out.out
    assert "BAD" in out.out and "empty mesh" in out.out and "degenerate mesh (flat" in out.out  # a line per mesh
    assert len(list((cache / "coacd").glob("*.npz"))) == 1  # the torus, ready for objects=mesh_dir
    assert main([*args, "strict=true"]) == 1
    assert "(cached)" in capsys.readouterr().out

    # a run reads the prepared torus from the cache, CoACD is not called, the bad ones are skipped
    monkeypatch.setattr(coacd, "run_coacd", lambda *a, **k: pytest.fail("CoACD ran on a prepared mesh"))
    objects = MeshDirObjectSet(adversarial_dir=str(folder), household_dir=str(folder), on_bad_mesh="skip",
                               cache_dir=str(cache), decomposition=FAST)
    with pytest.warns(UserWarning, match="empty.obj"):
        picks = objects.sample(np.random.default_rng(0), 1, 1)
    assert [p.name for p in picks] == ["torus", "torus"] and len(picks[0].collision_parts) >= 2


def test_a_pile_decomposes_only_the_meshes_it_draws_and_says_so(tmp_path, caplog):
    folder = tmp_path / "meshes"
    folder.mkdir()
    for i, major in enumerate((0.025, 0.03, 0.035, 0.04)):
        _torus(folder / f"torus{i}.obj", major)
    cache = tmp_path / "cache"
    objects = MeshDirObjectSet(adversarial_dir=str(folder), household_dir=str(folder), cache_dir=str(cache),
                               decomposition=FAST)
    with caplog.at_level(logging.WARNING, logger="mvp_tasks.objects.mesh_dir"):
        picks = objects.sample(np.random.default_rng(0), 1, 0)
    assert len(picks) == 1
    assert len(list((cache / "coacd").glob("*.npz"))) == 1  # one of four decomposed
    assert "not yet decomposed" in caplog.text and "prepare_objects.py" in caplog.text
    again = MeshDirObjectSet(adversarial_dir=str(folder), household_dir=str(folder), cache_dir=str(cache),
                             decomposition=FAST).sample(np.random.default_rng(0), 1, 0)
    assert [p.name for p in again] == [p.name for p in picks]  # the same seed, the same pile
