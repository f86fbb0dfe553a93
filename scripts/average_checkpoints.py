"""Average a training run's epoch checkpoints into one (SWA: mvp_tasks.perception.train.averaging).

    python scripts/average_checkpoints.py --run-dir data/train_v11 --epochs 150-220 \\
        --output mvp_tasks/perception/weights/resunet_clutter.pt

Takes ``<run-dir>/checkpoints/epoch_NNN.pt`` for the epochs in the range that exist,
re-estimates batch norm on seeded batches of the run's training shards, and scores the mean
on the run's selection images (``val_*``) and on its test images (``test_*``: the held-out
images no epoch was scored on; see scripts/eval_ggcnn.py), as scripts/train_ggcnn.py
scores its best epoch. Writes the checkpoint and its card; prints the card's metrics as JSON.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from dataclasses import replace
from pathlib import Path

import torch

from mvp_tasks.perception.train.averaging import average_checkpoints
from mvp_tasks.perception.train.dataset import GraspShardDataset, list_shards
from mvp_tasks.perception.train.evaluation import card_validation_split, held_out_metrics
from mvp_tasks.perception.weights import card_path, read_card, save_weights


def epoch_range(text: str) -> tuple[int, int]:
    """``"150-220"`` -> (150, 220); argparse error otherwise."""
    match = re.fullmatch(r"(\d+)-(\d+)", text.strip())
    if not match or int(match[1]) < 1 or int(match[1]) > int(match[2]):
        raise argparse.ArgumentTypeError(f"--epochs must be FIRST-LAST with 1 <= FIRST <= LAST, got {text!r}")
    return int(match[1]), int(match[2])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run-dir", required=True, help="a scripts/train_ggcnn.py run_dir")
    parser.add_argument("--epochs", required=True, type=epoch_range, help="FIRST-LAST, inclusive")
    parser.add_argument("--output", required=True, help="the averaged checkpoint (.pt; its .json card beside it)")
    parser.add_argument("--data-dir", default=None,
                        help="the run's shards (default: the data_dir its cards record)")
    parser.add_argument("--bn-batches", type=int, default=200,
                        help="training batches that re-estimate batch norm (0: average the statistics)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the batch-norm batches")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args(argv)
    if not args.output.endswith(".pt"):
        parser.error(f"--output must be a .pt file, got {args.output!r}")
    if args.bn_batches < 0:
        parser.error(f"--bn-batches must be >= 0, got {args.bn_batches}")
    torch.set_num_threads(args.threads)

    first, last = args.epochs
    folder = Path(args.run_dir) / "checkpoints"
    paths = [p for e in range(first, last + 1) if (p := folder / f"epoch_{e:03d}.pt").is_file()]
    if not paths:
        parser.error(f"--epochs {first}-{last}: no checkpoints epoch_NNN.pt in that range under {folder}")
    card = read_card(paths[-1])
    shards = {p.name: p for p in list_shards(args.data_dir or card.training["data_dir"])}
    missing = sorted((set(card.data["train_shards"]) | set(card.data["val_shards"])) - set(shards))
    if missing:
        parser.error(f"--data-dir lacks {len(missing)} shards of this run, e.g. {missing[0]}")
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
