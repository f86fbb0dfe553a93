"""IoU-accuracy of a GG-CNN checkpoint on grasp shards (scripts/make_grasp_dataset.py).

    python scripts/eval_ggcnn.py data_dir=data/grasps_v1                 # shipped default
    python scripts/eval_ggcnn.py data_dir=data/grasps_v1 weights=mvp_tasks/perception/weights/ggcnn_clutter.pt
    python scripts/eval_ggcnn.py data_dir=data/grasps_v1 images=all \\
        weights=../shared/reference/ggcnn_cornell_keras/<file>.hdf5       # the authors' GG-CNN

``images``:
- ``test`` (default): the checkpoint's held-out shards (its card's ``val_shards``) less the
  subset its training scored every epoch to pick the best one; an unbiased figure;
- ``val``: that subset; ``held_out``: both; ``all``: every shard in ``data_dir``
  (for weights trained elsewhere, such as the authors').

Prints one JSON object. ``breakdown=true`` adds why the top grasps miss (``classify_grasp``:
poor overlap, wrong angle, or off every label), the top-5 accuracy, the accuracy per
camera-height band, and the accuracy with the predicted rectangle drawn with the gripper's
jaw as the labels are (``<images>_iou_accuracy_gripper_jaw``), and that again with the peak
searched up to the image's border (``<images>_iou_accuracy_hand``, also per band: the labels'
own convention, whose ceiling is 100 %; the authors' figure keeps their jaw of width / 2 and
their 20 px border). ``precision=bf16`` runs the
forward passes in bfloat16 autocast, as ``perception.precision=bf16`` does at inference.
``oracle=true`` scores the images' own target maps instead of the network's outputs (through the
same post-processing and peak search): the metric's ceiling on these labels, what a network
that reproduced its training targets exactly would score. ``weights`` then only names the
card whose test images to use; the loss, 0 by construction, is left out.
``write_card=true`` records the ``test`` figures in the checkpoint's card (what
``scripts/train_ggcnn.py`` does at the end of a run); with ``oracle=true`` they go in as
``test_label_ceiling_*``, beside the network's.
"""

from __future__ import annotations

import json
import sys
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import torch
from omegaconf import OmegaConf

from mvp_tasks.cli import ToolError, run_tool
from mvp_tasks.perception.runtime import PRECISIONS, autocast
from mvp_tasks.perception.train.dataset import GraspShardDataset, list_shards
from mvp_tasks.perception.train.evaluation import (
    card_metrics,
    card_validation_split,
    held_out_metrics,
    miss_breakdown,
)
from mvp_tasks.perception.weights import card_path, default_weights_path, load_weights, save_weights
from mvp_tasks.validation import check_bool, check_choice, check_int

IMAGES = ("test", "val", "held_out", "all")


def main(argv: list[str] | None = None) -> int:
    return run_tool("eval_ggcnn", __doc__, evaluate, argv)


def evaluate(cfg) -> int:
    args = SimpleNamespace(**OmegaConf.to_container(cfg, resolve=True))
    args.weights = args.weights or str(default_weights_path())
    check_choice("images", args.images, IMAGES)
    check_choice("precision", args.precision, PRECISIONS)
    check_int("batch_size", args.batch_size, 1)
    check_int("threads", args.threads, 1)
    for name in ("breakdown", "oracle", "write_card"):
        check_bool(name, getattr(args, name))
    if args.write_card and args.images != "test":
        raise ToolError(f"write_card=true records test figures: needs images=test, got {args.images!r}")
    if args.write_card and args.precision != "fp32":
        raise ToolError(f"write_card=true records the fp32 figures training records: needs precision=fp32, "
                        f"got {args.precision!r}")
    torch.set_num_threads(args.threads)

    net, card = load_weights(args.weights)
    if args.oracle:
        net = None  # training._forward_batches: the targets stand in for the outputs
    shards = {p.name: p for p in list_shards(args.data_dir)}
    if args.images == "all":
        paths = sorted(shards.values())
    else:
        held = card.data.get("val_shards")
        if not held:
            raise ToolError(f"images={args.images}: the card of {args.weights} lists no held-out "
                            f"shards (data.val_shards); use images=all")
        missing = sorted(set(held) - set(shards))
        if missing:
            raise ToolError(f"data_dir={args.data_dir} lacks {len(missing)} held-out shards of "
                            f"this checkpoint, e.g. {missing[0]}: it was trained on other data")
        paths = [shards[name] for name in held]
    data = GraspShardDataset(paths, augment=False)
    if args.images == "all":
        indices = np.arange(len(data))
    else:
        val_idx, test_idx = card_validation_split(card, len(data))
        indices = {"test": test_idx, "val": val_idx,
                   "held_out": np.arange(len(data))}[args.images]
    if not len(indices):
        raise ToolError(f"images={args.images}: no images (the training scored every held-out one)")
    with autocast(args.precision):
        if args.breakdown:  # one forward pass gives both the figures and the breakdown
            report = breakdown(net, data, paths, indices, args.batch_size)
            scored = sum(report["outcomes"].values())
            accuracy = report["outcomes"]["hit"] / scored if scored else float("nan")
            metrics = card_metrics(args.images, report.pop("loss"), accuracy, scored)
            for figure in ("iou_accuracy_gripper_jaw", "iou_accuracy_hand",
                           "iou_accuracy_by_camera_height_m"):  # card figures too
                if report.get(figure) is not None:
                    metrics[f"{args.images}_{figure}"] = report[figure]
        else:
            metrics = held_out_metrics(net, data, indices, args.batch_size, prefix=args.images)
    if args.oracle:
        metrics.pop(f"{args.images}_loss")
    result = {"weights": args.weights, "network": card.network, "images": args.images,
              "scored": "target maps (oracle=true)" if args.oracle else "network outputs",
              "precision": args.precision, "shards": len(paths),
              "images_evaluated": int(len(indices)), **metrics}
    if args.breakdown:
        result["breakdown"] = report
    print(json.dumps(result, indent=2))
    if args.write_card:
        path = Path(args.weights)
        if path.suffix != ".pt":
            raise ToolError(f"write_card=true needs a .pt checkpoint, got {path.name}")
        if args.oracle:  # the labels' own figures: in the card beside the network's, never in their place
            metrics = {k.replace(f"{args.images}_", f"{args.images}_label_ceiling_", 1): v for k, v in metrics.items()}
            card_path(path).write_text(replace(card, metrics={**card.metrics, **metrics}).to_json() + "\n")
        else:
            save_weights(net, path, replace(card, metrics={**card.metrics, **metrics}))
        print(f"wrote {card_path(path)}", file=sys.stderr)
    return 0


def breakdown(net, data: GraspShardDataset, paths: list[Path], indices: np.ndarray, batch_size: int,
              band_m: float = 0.05) -> dict:
    """``miss_breakdown`` of the images, plus the IoU-accuracy per ``band_m`` band of camera
    height where the shards record it (``camera_height_m``, scripts/make_grasp_dataset.py)."""
    report = miss_breakdown(net, data, indices, batch_size)
    images, outcomes, hand = report.pop("images"), report.pop("per_image"), report.pop("per_image_hand")
    arrays = [np.load(p) for p in paths]
    if all("camera_height_m" in a.files for a in arrays):
        heights = np.concatenate([a["camera_height_m"] for a in arrays])[images]
        hit = np.array([o == "hit" for o in outcomes])
        hand_hit = None if hand is None else np.array(hand, dtype=bool)
        band = np.floor(heights / band_m + 1e-9).astype(int)
        report["iou_accuracy_by_camera_height_m"] = {
            f"{b * band_m:.2f}-{(b + 1) * band_m:.2f}": {
                "iou_accuracy": float(hit[band == b].mean()),
                **({} if hand_hit is None else {"iou_accuracy_hand": float(hand_hit[band == b].mean())}),
                "images": int((band == b).sum())}
            for b in sorted(set(band.tolist()))}
    return report


if __name__ == "__main__":
    raise SystemExit(main())
