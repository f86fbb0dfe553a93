"""Average a training run's epoch checkpoints into one (SWA: mvp_tasks.perception.train.averaging).

    python scripts/average_checkpoints.py run_dir=data/train_v11 epochs=150-220 \\
        output=mvp_tasks/perception/weights/resunet_clutter.pt

Takes ``<run_dir>/checkpoints/epoch_NNN.pt`` for the epochs in the range that exist,
re-estimates batch norm on seeded batches of the run's training shards, and scores the mean
on the run's selection images (``val_*``) and on its test images (``test_*``: the held-out
images no epoch was scored on; see scripts/eval_ggcnn.py), as scripts/train_ggcnn.py
scores its best epoch. Writes the checkpoint and its card; prints the card's metrics as JSON.
"""

from __future__ import annotations

import json
import re
import sys
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import torch
from omegaconf import OmegaConf

from mvp_tasks.cli import ToolError, run_tool
from mvp_tasks.perception.train.averaging import average_checkpoints
from mvp_tasks.perception.train.dataset import GraspShardDataset, list_shards
from mvp_tasks.perception.train.evaluation import card_validation_split, held_out_metrics
from mvp_tasks.perception.weights import card_path, read_card, save_weights
from mvp_tasks.validation import check_int


def epoch_range(text) -> tuple[int, int]:
    """``"150-220"`` -> (150, 220); a ToolError otherwise."""
    match = re.fullmatch(r"(\d+)-(\d+)", str(text).strip())
    if not match or int(match[1]) < 1 or int(match[1]) > int(match[2]):
        raise ToolError(f"epochs must be FIRST-LAST with 1 <= FIRST <= LAST, got {text!r}")
    return int(match[1]), int(match[2])


def main(argv: list[str] | None = None) -> int:
    return run_tool("average_checkpoints", __doc__, average, argv)


def average(cfg) -> int:
    args = SimpleNamespace(**OmegaConf.to_container(cfg, resolve=True))
    args.epochs = epoch_range(args.epochs)
    args.output = str(args.output)
    if not args.output.endswith(".pt"):
        raise ToolError(f"output must be a .pt file, got {args.output!r}")
    check_int("bn_batches", args.bn_batches, 0)
    check_int("seed", args.seed, 0)
    check_int("threads", args.threads, 1)
    torch.set_num_threads(args.threads)

    first, last = args.epochs
    folder = Path(args.run_dir) / "checkpoints"
    paths = [p for e in range(first, last + 1) if (p := folder / f"epoch_{e:03d}.pt").is_file()]
    if not paths:
        raise ToolError(f"epochs={first}-{last}: no checkpoints epoch_NNN.pt in that range under {folder}")
    card = read_card(paths[-1])
    shards = {p.name: p for p in list_shards(args.data_dir or card.training["data_dir"])}
    missing = sorted((set(card.data["train_shards"]) | set(card.data["val_shards"])) - set(shards))
    if missing:
        raise ToolError(f"data_dir lacks {len(missing)} shards of this run, e.g. {missing[0]}")
    batch = card.training.get("batch_size", 8)
    train = GraspShardDataset([shards[n] for n in card.data["train_shards"]],
                              augment=card.training.get("augment", True), seed=args.seed)
    net, card = average_checkpoints(paths, train, args.bn_batches, batch, args.seed)

    held_out = GraspShardDataset([shards[n] for n in card.data["val_shards"]], augment=False)
    val_idx, test_idx = card_validation_split(card, len(held_out))
    metrics = held_out_metrics(net, held_out, val_idx, batch, prefix="val")
    if len(test_idx):
        metrics.update(held_out_metrics(net, held_out, test_idx, batch, prefix="test"))
    save_weights(net, args.output, replace(card, metrics=metrics))
    print(json.dumps({"output": args.output, "checkpoints": len(paths), **metrics}, indent=2))
    print(f"wrote {card_path(args.output)}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
