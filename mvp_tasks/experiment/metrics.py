"""Table II metrics (Morrison et al. 2019, Sec. VI): success rate, mean time per pick, MPPH, views."""

from __future__ import annotations

import math

import numpy as np

from mvp_tasks.datatypes import GRASP_REASONS, GraspReason
from mvp_tasks.experiment.records import NO_GRASP, PUSHED, is_grasp_attempt


def wilson_interval(successes: int, attempts: int, z: float = 1.959964) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion (95 % for the default z)."""
    if attempts <= 0:
        return (float("nan"), float("nan"))
    if not 0 <= successes <= attempts:
        raise ValueError(f"successes must be in [0, attempts={attempts}], got {successes}")
    p = successes / attempts
    denom = 1 + z * z / attempts
    centre = (p + z * z / (2 * attempts)) / denom
    half = z * math.sqrt(p * (1 - p) / attempts + z * z / (4 * attempts * attempts)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def mpph(mean_time_s: float, success_rate: float) -> float:
    """Mean picks per hour: 3600 / mean time per pick x success rate."""
    if not (mean_time_s > 0):
        return float("nan")
    return 3600.0 / mean_time_s * success_rate


def summarize(records: list[dict]) -> dict:
    """The paper's metrics over attempt records (each with success, sim_time_s, viewpoints, pile).

    An attempt is an executed grasp: a ``NO_GRASP`` record (a reach that executed nothing: its map
    held no cell to pick, or, under the early end, nothing the hand could execute) is counted under
    that name and in ``reasons``, not in the attempts, the success rate, the times or the viewpoints;
    so is a push (``PUSHED``, counted as ``pushes``), whose time the next attempt's includes.
    """
    grasps = [r for r in records if is_grasp_attempt(r)]
    n = len(grasps)
    k = sum(bool(r["success"]) for r in grasps)
    times = np.array([r["sim_time_s"] for r in grasps], dtype=float)
    views = np.array([r["viewpoints"] for r in grasps], dtype=float)
    rate = k / n if n else float("nan")
    mean_time = float(times.mean()) if n else float("nan")
    lo, hi = wilson_interval(k, n)
    reasons: dict[str, int] = {}
    for r in records:
        reasons[r["reason"]] = reasons.get(r["reason"], 0) + 1
    return {
        "attempts": n,
        "successes": k,
        NO_GRASP: sum(r["reason"] == NO_GRASP for r in records),
        "pushes": sum(r["reason"] == PUSHED for r in records),
        "success_rate": rate,
        "success_rate_ci95": [lo, hi],
        "mean_time_s": mean_time,
        "mpph": mpph(mean_time, rate) if n else float("nan"),
        # the interval of MPPH that follows from the success-rate interval at the observed mean time
        "mpph_ci95": [mpph(mean_time, lo), mpph(mean_time, hi)] if n else [float("nan")] * 2,
        "mean_viewpoints": float(views.mean()) if n else float("nan"),
        "piles": len({r["pile"] for r in records}),
        "reasons": reasons,
    }


#: Every way an attempt (an executed grasp) ends: ``record["reason"]``, the arm's grasp outcomes.
ATTEMPT_REASONS = GRASP_REASONS
#: Grasps whose centre lies closer than this to an inner wall count as "near a wall".
NEAR_WALL_M = 0.05


def _rate(numerator: int, denominator: int) -> float:
    return numerator / denominator if denominator else float("nan")


def diagnose(records: list[dict]) -> dict:
    """Why attempts ended, from the records' diagnostic fields (absent fields count as unknown).

    ``reason_share``: each reason's share of the attempts (executed grasps, as in ``summarize``);
    ``collision_near_wall`` /
    ``collision_far_from_wall``: the collision rate of executed grasps centred within / beyond
    ``NEAR_WALL_M`` of an inner wall (``near_wall_share``: the share of executed grasps near a
    wall); ``aimed_at_floor``: the share of executed grasps with no object under the centre;
    ``grasp_valid``: the share of judged grasps that match a ground-truth grasp;
    ``valid_but_failed``: of those valid ones, the share that failed (execution failures of grasps
    that were right); ``executable_valid_but_failed``: the same of the valid ones the hand could
    also execute as planned (``executable``; a grasp tried anyway is raised above the depth it
    was judged at); ``invalid_but_succeeded``: of the judged ones that match none, the share
    that succeeded (where the judge and the outcome disagree the other way); ``judged``: how many
    attempts were judged; ``executable_share``: the share of attempts whose grasp the hand could
    execute cleanly (``executable``; the others were tried anyway, under the paper's protocol),
    and ``executable_success`` their success rate.
    """
    records = [r for r in records if is_grasp_attempt(r)]
    n = len(records)
    reasons = {reason: 0 for reason in ATTEMPT_REASONS}
    for r in records:
        reasons[r["reason"]] = reasons.get(r["reason"], 0) + 1
    executed = [r for r in records if r.get("wall_margin_m") is not None]
    near = [r for r in executed if r["wall_margin_m"] < NEAR_WALL_M]
    far = [r for r in executed if r["wall_margin_m"] >= NEAR_WALL_M]
    with_target = [r for r in executed if "target_object" in r]
    judged = [r for r in records if r.get("grasp_valid") is not None]
    valid = [r for r in judged if r["grasp_valid"]]
    invalid = [r for r in judged if not r["grasp_valid"]]
    flagged = [r for r in records if r.get("executable") is not None]
    executable = [r for r in flagged if r["executable"]]

    def collisions(rs):
        return sum(r["reason"] == GraspReason.COLLISION for r in rs)

    return {
        "reason_share": {reason: _rate(count, n) for reason, count in reasons.items()},
        "near_wall_share": _rate(len(near), len(executed)),
        "collision_near_wall": _rate(collisions(near), len(near)),
        "collision_far_from_wall": _rate(collisions(far), len(far)),
        "aimed_at_floor": _rate(sum(r["target_object"] is None for r in with_target), len(with_target)),
        "judged": len(judged),
        "grasp_valid": _rate(len(valid), len(judged)),
        "valid_but_failed": _rate(sum(not r["success"] for r in valid), len(valid)),
        "executable_valid_but_failed": _rate(sum(not r["success"] for r in valid if r.get("executable")),
                                             sum(bool(r.get("executable")) for r in valid)),
        "invalid_but_succeeded": _rate(sum(bool(r["success"]) for r in invalid), len(invalid)),
        "executable_share": _rate(len(executable), len(flagged)),
        "executable_success": _rate(sum(bool(r["success"]) for r in executable), len(executable)),
    }


#: A camera position this close to the workspace's edge (|x| or |y|, m) counts as on the edge.
EDGE_XY_M = 0.145
#: A reach step whose vertical part is this share of its length (+-0.03) descends at the cap
#: (``controller.min_descent_share``, 0.3 by default).
CAPPED_DESCENT_SHARE = 0.3
#: A camera position below this height (m) is in the shipped detector's weakest band on its card
#: (0.20-0.25 m).
LOW_VIEW_Z_M = 0.25


def reach_statistics(records: list[dict], edge_xy_m: float = EDGE_XY_M,
                     capped_share: float = CAPPED_DESCENT_SHARE, low_z_m: float = LOW_VIEW_Z_M) -> dict:
    """How the camera moved, over every reach's recorded trajectory: the share of its positions on
    the workspace's edge (``edge_share``) and below ``low_z_m`` (``low_share``), and of its moving
    steps that descend at the cap (``capped_share``: the vertical part within 0.03 of
    ``capped_share`` of the step's length)."""
    on_edge = low = positions = capped = moving = 0
    for r in records:
        path = np.asarray(r.get("trajectory") or [], dtype=float).reshape(-1, 3)
        on_edge += int(np.sum(np.any(np.abs(path[:, :2]) >= edge_xy_m, axis=1)))
        low += int(np.sum(path[:, 2] < low_z_m))
        positions += len(path)
        steps = np.diff(path, axis=0)
        length = np.linalg.norm(steps, axis=1)
        share = np.abs(steps[length > 1e-4, 2]) / length[length > 1e-4]
        capped += int(np.sum(np.abs(share - capped_share) <= 0.03))
        moving += len(share)
    return {"edge_share": _rate(on_edge, positions), "low_share": _rate(low, positions),
            "capped_share": _rate(capped, moving)}
