"""Execute the ground truth's own grasps, one at a time from each settled pile, and say how each
held or was lost: ``python scripts/grasp_trials.py [piles=6] [per_object=2] ['app=["KEY=VALUE",...]']``.

Execution without perception (``mvp_tasks.experiment.grasp_trials``): for each pile, up to
``per_object`` of every object's ground-truth grasps, the pile put back as it settled before
each. ``app`` takes overrides of the experiment's config as for ``scripts/run.py`` (the world,
the arm, ``experiment.grasp_depth_m`` ...); with ``default_labels`` the ground truth keeps the
default arm's and experiment's rule, so that runs with different ``app`` execute the same
grasps. Writes ``trials.jsonl`` (a line per trial, as it happens; a run into the same ``out``
resumes) and ``summary.json`` into ``out``, and prints the summary.
"""

from __future__ import annotations

import json
from pathlib import Path

from mvp_tasks.cli import CONF_DIR, ToolError, run_tool
from mvp_tasks.validation import check_int, check_positive


def grasp_trials(cfg) -> int:
    from hydra import compose, initialize_config_dir

    from mvp_tasks.experiment.app import ConfigError, build
    from mvp_tasks.experiment.grasp_trials import run_trials, summarize_trials
    from mvp_tasks.experiment.results import write_json_atomic

    piles = check_int("piles", cfg.piles, 1)
    start = check_int("pile_start", cfg.pile_start, 0)
    per_object = check_int("per_object", cfg.per_object, 1)
    seed = check_int("seed", cfg.seed, 0)
    height = check_positive("start_height_m", cfg.start_height_m)
    out = Path(cfg.out)
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        app = compose("config", overrides=[*cfg.app, f"output_dir={out}"])
        default = compose("config", overrides=[o for o in cfg.app if o.startswith(("task.", "objects."))])
    try:
        world, settings = build(app)
    except ConfigError as exc:
        raise ToolError(f"app: {exc}") from None
    if cfg.default_labels:  # the same grasps whatever the arm and experiment overrides
        world.ground_truth.use_rule(default_rule(default))

    def progress(r: dict) -> None:
        print(f"pile {r['pile']} trial {r['trial']}: {r['object']} {r['reason']}"
              + (f" (lost in {r['lost_in']}, slip {r['slip_m'] * 100:.1f} cm, turn {r['turn_deg']:.0f} deg)"
                 if r["held"] is not None and not r["success"] else ""), flush=True)

    try:
        records = run_trials(world, settings, range(start, start + piles), per_object, seed, height, out, progress)
    finally:
        world.env.close()
    summary = summarize_trials(records)
    write_json_atomic(out / "summary.json", summary)
    print(json.dumps(summary, indent=1))
    return 0


def default_rule(app):
    """The ground truth's rule for a grasp the hand executes, under ``app``'s arm and experiment."""
    from hydra.utils import instantiate

    settings = instantiate(app.experiment)
    return instantiate(app.arm).execution_rule(settings.grasp_depth_m, settings.min_grip_depth_m)


def main(argv: list[str] | None = None) -> int:
    return run_tool("grasp_trials", __doc__, grasp_trials, argv)


if __name__ == "__main__":
    raise SystemExit(main())
