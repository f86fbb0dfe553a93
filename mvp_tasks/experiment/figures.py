"""The paper's figures from results files: camera paths (Fig. 5), time vs objects left (Fig. 6),
and success rates with their intervals."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from mvp_tasks.experiment.metrics import wilson_interval  # noqa: E402
from mvp_tasks.experiment.records import is_grasp_attempt  # noqa: E402
from mvp_tasks.experiment.results import read_results  # noqa: E402
from mvp_tasks.experiment.rows import RowKey  # noqa: E402

BIN_HALF_M = 0.15
#: The camera heights (m) the paths' colours span: the reach's start and final height.
PATH_HEIGHTS = plt.Normalize(0.2, 0.5)


def _draw_bin(ax) -> None:
    ax.add_patch(plt.Rectangle((-BIN_HALF_M, -BIN_HALF_M), 2 * BIN_HALF_M, 2 * BIN_HALF_M, fill=False,
                               color="0.3", lw=1.5))
    ax.set_xlim(-0.2, 0.2)
    ax.set_ylim(-0.2, 0.2)
    ax.set_xticks(np.linspace(-0.2, 0.2, 5))
    ax.set_yticks(np.linspace(-0.2, 0.2, 5))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def draw_paths(ax, records: list[dict], title: str, max_paths: int = 30) -> None:
    """Camera paths seen from above, coloured by height, with the executed grasps (Fig. 5 style)."""
    _draw_bin(ax)
    norm = PATH_HEIGHTS
    for record in records[:max_paths]:
        path = np.asarray(record.get("trajectory") or [], dtype=float)
        if len(path) == 0:
            continue
        ax.plot(path[:, 0], path[:, 1], color="0.75", lw=0.6, zorder=1)
        ax.scatter(path[:, 0], path[:, 1], c=path[:, 2], cmap="viridis", norm=norm, s=4, zorder=2)
        grasp = record.get("grasp")
        if grasp:
            x, y, _ = grasp["center_xyz"]
            ax.plot(x, y, "o" if record["success"] else "x", color="tab:green" if record["success"] else "tab:red",
                    ms=5, zorder=3)
    ax.set_title(title, fontsize=9)


def plot_run(output_dir: Path) -> Path | None:
    """``trajectories.png`` of one run: every attempt's camera path and grasp."""
    output_dir = Path(output_dir)
    records = read_results(output_dir / "results.jsonl")
    if not records:
        return None
    fig, ax = plt.subplots(figsize=(5, 5))
    draw_paths(ax, records, f"{len(records)} attempts: camera paths (colour: height), grasps (o ok, x failed)")
    path = output_dir / "trajectories.png"
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def plot_paths_comparison(runs, out_path: Path) -> Path:
    """Fig. 5: camera paths for MVP gamma = 0.1, gamma = 0.7 and the fixed spiral (what is present),
    the first 12 attempts of each, coloured by the camera's height; grasps: o succeeded, x failed."""
    wanted = [RowKey.mvp(0.1), RowKey.mvp(0.7), RowKey.fixed(50), RowKey.fixed(25)]
    chosen = [r for w in wanted for r in runs if r.key == w][:3] or runs[:3]
    fig, axes = plt.subplots(1, max(len(chosen), 1), figsize=(4.2 * max(len(chosen), 1) + 0.8, 4.4), squeeze=False,
                             layout="constrained")
    for ax, run in zip(axes[0], chosen):
        draw_paths(ax, run.records, run.label, max_paths=12)
    fig.colorbar(plt.cm.ScalarMappable(PATH_HEIGHTS, "viridis"), ax=list(axes[0]), label="camera height (m)",
                 fraction=0.02, pad=0.02)
    fig.savefig(out_path, dpi=120)
    plt.close(fig)
    return out_path


def time_by_objects(records: list[dict]) -> dict[int, np.ndarray]:
    """Time per pick (simulated s) of the executed grasps, by the objects in the bin at their start;
    reaches that executed nothing and pushes are not picks (``is_grasp_attempt``)."""
    by_count: dict[int, list[float]] = {}
    for r in records:
        if is_grasp_attempt(r):
            by_count.setdefault(int(r["objects_in_bin"]), []).append(float(r["sim_time_s"]))
    return {count: np.array(times) for count, times in sorted(by_count.items())}


def relative_time_curve(records: list[dict]) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Fig. 6 as the paper draws it: per count of objects in the bin, the mean time per pick and its
    standard deviation, both relative to the mean time with one object (Morrison et al. 2019,
    Fig. 6); None without a pick from a bin of one object."""
    by_count = time_by_objects(records)
    if 1 not in by_count:
        return None
    one = float(np.mean(by_count[1]))
    counts = np.array(list(by_count))
    return (counts, np.array([np.mean(t) for t in by_count.values()]) / one,
            np.array([np.std(t) for t in by_count.values()]) / one)


def plot_time_vs_objects(runs, out_path: Path) -> Path:
    """Fig. 6: left, as the paper draws it, the paper's MVP rows pooled (all gamma) and single view,
    mean time per pick relative to one object with one standard deviation shaded; right, every
    row's mean time per pick against the objects left in the bin."""
    fig, (rel, ax) = plt.subplots(1, 2, figsize=(13, 4.2), gridspec_kw={"width_ratios": [1, 1.25]})
    pooled = [("MVP, all gamma", [r for run in runs if run.key.is_paper_mvp for r in run.records])]
    pooled += [(run.label, run.records) for run in runs if run.key == RowKey.single_view()]
    for label, records in pooled:
        curve = relative_time_curve(records)
        if curve is None:
            continue
        counts, mean, std = curve
        line, = rel.plot(counts, 100 * mean, marker="o", ms=3, label=label)
        rel.fill_between(counts, 100 * (mean - std), 100 * (mean + std), color=line.get_color(), alpha=0.15)
    rel.axhline(100, color="0.5", lw=0.8)
    rel.set_xlabel("objects in the bin")
    rel.set_ylabel("mean time per pick, % of one object's")
    rel.set_title("as the paper's Fig. 6 (shaded: 1 std)", fontsize=9)
    ax.set_prop_cycle(color=plt.cm.tab20.colors)  # 13 Table II rows: tab10 would repeat colours
    for run in runs:
        by_count = time_by_objects(run.records)
        ax.plot(list(by_count), [np.mean(t) for t in by_count.values()], marker="o", ms=3, label=run.label)
    ax.set_xlabel("objects in the bin")
    ax.set_ylabel("mean time per pick (s)")
    ax.set_title("every row", fontsize=9)
    for a in (rel, ax):
        a.xaxis.set_major_locator(MaxNLocator(integer=True))
        a.invert_xaxis()
        a.grid(alpha=0.3)
    rel.legend(fontsize=7, loc="upper left")
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)
    return out_path


def plot_success_rates(runs, out_path: Path) -> Path:
    """Success rate of every configuration with its Wilson 95 % interval."""
    fig, ax = plt.subplots(figsize=(7, 0.45 * len(runs) + 1.2))
    counts = [(run.summary["successes"], run.summary["attempts"]) for run in runs]
    for i, (k, n) in enumerate(counts):
        lo, hi = wilson_interval(k, n)
        below, above = max(0.0, k / n - lo), max(0.0, hi - k / n)  # rounding: Wilson's bound of 5 of 5 < 1
        ax.errorbar(100 * k / n, i, xerr=[[100 * below], [100 * above]], fmt="o", capsize=3)
    ax.set_yticks(range(len(runs)), [f"{r.label} (n={n})" for r, (_, n) in zip(runs, counts)], fontsize=8)
    ax.set_xlabel("success rate (%) with Wilson 95 % interval")
    ax.set_xlim(0, 100)
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    fig.savefig(out_path, dpi=120)
    plt.close(fig)
    return out_path
