"""One pile's depth as the D435 model gives it, from each camera height, with the lost pixels
marked by what they show: ``python scripts/sensor_figure.py [pile=0] [heights=[0.5,0.25]] [out=PNG]``.

Each panel is the wrist camera's depth (the default 300 x 300 crop) straight above the bin's centre;
pixels without depth are red over black objects, blue over transparent ones, orange over specular
ones and grey elsewhere (edges, random dropout, nearer than the minimum range); a transparent
pixel that kept a depth reads the floor behind it. The caption counts, per material, the share of
its pixels that kept a depth.
"""

from __future__ import annotations

from pathlib import Path

from mvp_tasks.cli import ToolError, run_tool


def sensor_figure(cfg) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from hydra.utils import instantiate

    from mvp_tasks.arm.panda import PandaArm
    from mvp_tasks.experiment.settings import ExperimentSettings
    from mvp_tasks.objects.model import MATERIALS
    from mvp_tasks.tasks import make_env, read_wrist_frame
    from mvp_tasks.tasks.wrist_camera import _sapien_camera, pixel_surfaces
    from mvp_tasks.validation import check_int

    pile, seed = check_int("pile", cfg.pile, 0), check_int("seed", cfg.seed, 0)
    heights = [float(h) for h in cfg.heights]
    if not heights or any(not 0.15 <= h <= 0.6 for h in heights):
        raise ToolError(f"heights must be camera heights in [0.15, 0.6] m, got {list(cfg.heights)}")
    task = {k: v for k, v in cfg.task.items() if k != "_target_"}
    env = make_env(object_set=instantiate(cfg.objects), sensor=instantiate(cfg.sensor), **task)
    try:
        pile_seed = ExperimentSettings(seed=seed).pile_seed(pile)
        env.reset(seed=pile_seed)
        base = env.unwrapped
        arm = PandaArm(env=env, seed=pile_seed)
        fig, axes = plt.subplots(1, len(heights), figsize=(4.2 * len(heights), 4.6), squeeze=False)
        colours = {"black": (0.9, 0.1, 0.1), "transparent": (0.1, 0.4, 1.0), "specular": (1.0, 0.6, 0.0)}
        for ax, height in zip(axes[0], heights):
            arm.move_to_start(np.array([0.0, 0.0, height]))
            frame = read_wrist_frame(env)
            camera = _sapien_camera(env)
            material = pixel_surfaces(camera.get_picture("PositionSegmentation"), base.material_codes, frame.K,
                                      frame.cam_to_world).material
            depth = frame.depth_m
            image = plt.get_cmap("viridis")(np.clip((depth - np.nanmin(depth)) / np.ptp(depth[np.isfinite(depth)]),
                                                    0, 1))[..., :3]
            lost = ~np.isfinite(depth)
            image[lost] = 0.55
            kept = []
            for name, colour in colours.items():
                shows = material == MATERIALS.index(name)
                image[lost & shows] = colour
                if shows.any():
                    kept.append(f"{name} {100 * np.isfinite(depth[shows]).mean():.0f} %")
            ax.imshow(image)
            ax.set_title(f"camera {height:.2f} m above the floor", fontsize=10)
            ax.set_xlabel("depth kept: " + (", ".join(kept) or "no challenging object in view"), fontsize=8)
            ax.set_xticks([])
            ax.set_yticks([])
        fig.suptitle(f"Pile {pile} (seed {seed}) through the D435 model; lost: red black, blue transparent, "
                     "orange specular, grey other", fontsize=9)
        out = Path(cfg.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.tight_layout()
        fig.savefig(out, dpi=90)
        print(f"wrote {out}")
    finally:
        env.close()
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_tool("sensor_figure", __doc__, sensor_figure, argv)


if __name__ == "__main__":
    raise SystemExit(main())
