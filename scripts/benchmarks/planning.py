"""Planning speed: one grid-map update from a 300 x 300 detection plus one MVP command.

The figures (seconds unless named otherwise, medians over single updates, one thread):

- ``add_observation_s``: ``GridMap.add_observation`` for 90 000 points on the 68 x 68 map;
- ``command_s``: ``MVPPolicy(gamma=0.1).command`` right after it (caches cold);
- ``update_s``: the two together (target <= 2 ms);
- ``reference_add_observation_s``: a plain update that bins with ``np.unique`` over
  (ix, iy, angle bin, quality bin) rows, the way the authors' code does
  (``tests/core/grid_map_reference.py``, the test oracle of ``GridMap``);
- ``speedup_vs_np_unique``: reference / ``add_observation_s`` (target >= 10).

The detection is synthetic: a 300 x 300 crop of a 640 x 480 camera (58 deg vertical FOV) looking
straight down from 0.35 m, a floor with 20 blob-shaped objects, 3 % dropout (NaN depth); world
points float64, quality / angle / width float32 as ``GraspMaps`` are. Both maps are checked to
hold the same histograms before anything is timed. Timings are thread CPU time
(``time.thread_time``), so that other processes on a shared machine do not inflate them;
``update_wall_s`` is the wall-clock median of the same updates.
"""

from __future__ import annotations

import math
import os
import sys
import time
from pathlib import Path

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one thread, if numpy is not imported yet

import numpy as np  # noqa: E402

from mvp_tasks.mapping.grid_map import GridMap, GridSpec  # noqa: E402
from mvp_tasks.planning.mvp import MVPPolicy  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "core"))
from grid_map_reference import ReferenceGridMap, check_same, synthetic_detection  # noqa: E402

CAMERA_XYZ = np.array([0.01, -0.005, 0.35])  # synthetic_detection's camera
UPDATES_PER_REACH = 40  # the map is reset (untimed) after this many updates


def run(repeats: int) -> dict[str, float]:
    """Medians over ``repeats`` x 20 updates (reference: ``repeats`` x 2)."""
    rng = np.random.default_rng(0)
    spec = GridSpec()
    detection = synthetic_detection(rng)
    grid, ref = GridMap(spec), ReferenceGridMap(spec)
    grid.add_observation(*detection)
    ref.add_observation(*detection)
    check_same(grid, ref)

    policy = MVPPolicy(gamma=0.1)
    policy.reset(CAMERA_XYZ)
    adds, commands, updates, walls = [], [], [], []
    clock = time.thread_time
    for k in range(5 + 20 * repeats):
        if k % UPDATES_PER_REACH == 0:
            grid.reset()
        w0, t0 = time.perf_counter(), clock()
        grid.add_observation(*detection)
        t1 = clock()
        v = policy.command(grid, CAMERA_XYZ)
        t2, w2 = clock(), time.perf_counter()
        if v is None or not math.isclose(float(np.linalg.norm(v)), 1.0, abs_tol=1e-12):
            raise AssertionError(f"MVPPolicy.command gave {v!r}, not a unit velocity")
        if k >= 5:
            adds.append(t1 - t0)
            commands.append(t2 - t1)
            updates.append(t2 - t0)
            walls.append(w2 - w0)

    reference = []
    for _ in range(2 * repeats):
        t0 = clock()
        ref.add_observation(*detection)
        reference.append(clock() - t0)

    add_s = float(np.median(adds))
    ref_s = float(np.median(reference))
    return {
        "points_per_update": int(detection[0].shape[0]),
        "add_observation_s": add_s,
        "command_s": float(np.median(commands)),
        "update_s": float(np.median(updates)),
        "update_wall_s": float(np.median(walls)),
        "reference_add_observation_s": ref_s,
        "speedup_vs_np_unique": ref_s / add_s,
    }
