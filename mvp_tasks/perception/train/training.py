"""Training GG-CNN on grasp shards: the loop behind ``scripts/train_ggcnn.py``.

As GG-CNN (Morrison et al., RSS 2018, Sec. IV-C): the loss is the sum of the mean squared
errors of the four outputs (Q, cos 2phi, sin 2phi, width / 150), optimised with Adam; an
epoch is a fixed number of batches (the authors' ``batches_per_epoch``) so its cost does
not grow with the data. With ``quality_activation="sigmoid"`` the quality term is a log-loss
instead (:func:`.losses.loss_terms`). Validation uses held-out *shards* (whole scenes) and reports the
loss and the rectangle IoU-accuracy of the top quality peak, computed after the same
post-processing as at inference (:mod:`.evaluation`).
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import torch
from torch.utils.data import DataLoader

from mvp_tasks.perception.networks import (
    NETWORKS,
    OUTPUT_CHANNELS,
    build_network,
    check_quality_activation,
)
from mvp_tasks.perception.runtime import autocast, check_precision, retain_freed_memory
from mvp_tasks.perception.train.dataset import GraspShardDataset, list_shards, split_shards
from mvp_tasks.perception.train.evaluation import evaluate, held_out_metrics, validation_split
from mvp_tasks.perception.train.losses import init_quality_prior, loss_terms
from mvp_tasks.perception.weights import WeightCard, load_weights, save_weights

log = logging.getLogger(__name__)


#: Learning-rate schedules: Adam at ``lr`` throughout (the authors'), or a per-step cosine decay
#: from ``lr`` to 1 % of it over all ``epochs`` (Loshchilov and Hutter, SGDR, ICLR 2017).
LR_SCHEDULES = ("constant", "cosine")

#: What picks the checkpoint that ships: the validation images' IoU-accuracy (ties broken by the
#: loss), or their loss alone (a few hundred images' hits vary by several points between epochs
#: that the loss tells apart).
SELECTION_CRITERIA = ("iou_accuracy", "loss")


def selection_score(select_by: str, val_acc: float, val_loss: float) -> tuple[float, ...]:
    """An epoch's rank under :data:`SELECTION_CRITERIA` ``select_by``: higher is better (an
    accuracy of NaN, no labelled validation image, ranks lowest)."""
    if select_by == "loss":
        return (-val_loss,)
    return (-np.inf if np.isnan(val_acc) else val_acc, -val_loss)


def learning_rate(config: TrainConfig, step: int, total_steps: int) -> float:
    """The learning rate of optimiser step ``step`` (0-based) of ``total_steps``."""
    if config.lr_schedule == "constant":
        return config.lr
    floor = 0.01 * config.lr
    return floor + 0.5 * (config.lr - floor) * (1.0 + np.cos(np.pi * step / max(total_steps, 1)))


#: Weight initialisations: the networks' own (Keras' glorot_uniform) or rescaled to the data.
INITS = ("data", "glorot")


def hidden_layers(net: torch.nn.Module) -> list[torch.nn.Module]:
    """The convolutions of ``net`` before its output ``heads``, in forward order."""
    heads = set(net.heads.modules())
    return [m for m in net.modules()
            if isinstance(m, (torch.nn.Conv2d, torch.nn.ConvTranspose2d)) and m not in heads]


def scale_to_data(net: torch.nn.Module, x: torch.Tensor, head_spread: float = 0.1) -> list[float]:
    """Rescale each layer so that its output has unit spread on ``x`` (the heads: ``head_spread``).

    Layer-sequential unit-variance initialisation (Mishkin and Matas, "All you need is a
    good init", ICLR 2016), without the orthonormal step. GG-CNN's input is depth minus
    its mean, clipped to +-1: in a bin seen from 0.2-0.5 m its spread is ~0.03, so with
    glorot weights every layer's signal starts far too small and Adam spends thousands of
    steps growing the first layer. The heads start small so the first loss is near that of
    an all-zero prediction. Architecture and pre-processing are unchanged. Returns the
    factor each layer (hidden layers in forward order, then the heads) was divided by.
    """
    factors = []
    heads = [m for m in net.heads.modules() if isinstance(m, torch.nn.Conv2d)]
    with torch.no_grad():
        for layer in hidden_layers(net) + heads:
            spread = []
            handle = layer.register_forward_hook(lambda _m, _i, out, seen=spread: seen.append(float(out.std())))
            try:
                net(x)
            finally:
                handle.remove()
            std = spread[0]
            if not np.isfinite(std) or std <= 0.0:
                raise ValueError(f"scale_to_data: {type(layer).__name__} output spread is {std} "
                                 "on the initialisation batch (an all-constant input?)")
            factor = std / (head_spread if layer in heads else 1.0)
            layer.weight.div_(factor)
            if layer.bias is not None:
                layer.bias.div_(factor)
            factors.append(factor)
    return factors


@dataclass(frozen=True)
class TrainConfig:
    """Everything one training run depends on (the Hydra schema of conf/train/ggcnn.yaml).

    ``batches_per_epoch``: None for one pass over the training images per epoch.
    ``max_val_images``: cap on validation images per epoch (a seeded subset), None for all.
    ``lr_schedule``: see :data:`LR_SCHEDULES` (a time limit cuts a cosine schedule short).
    ``select_by``: which epoch is kept as the best, :data:`SELECTION_CRITERIA`.
    ``time_limit_min``: stop after the first epoch that ends past this many minutes.
    ``output``: where the best checkpoint (.pt, with its .json card) goes; per-epoch
    checkpoints and ``metrics.jsonl`` go to ``run_dir``. ``init_from``: a checkpoint (.pt
    with its card) of the same network to go on training from, instead of ``init``; the run's
    held-out shards must be held out from its training too (:func:`check_continuation`).
    ``quality_activation``: ``"none"`` (GG-CNN: a linear quality head, trained by MSE like
    the other outputs) or ``"sigmoid"`` (quality is a probability, trained by log-loss; see
    :func:`loss_terms`). ``precision``: the training forward pass's arithmetic
    (:data:`~mvp_tasks.perception.runtime.PRECISIONS`; the loss, weights and Adam stay float32;
    validation runs in float32).
    """

    data_dir: str
    output: str
    run_dir: str
    network: str = "resunet"
    seed: int = 0
    epochs: int = 20
    batch_size: int = 8
    batches_per_epoch: int | None = 100
    lr: float = 1e-3
    lr_schedule: str = "constant"
    positive_weight: float = 10.0
    val_fraction: float = 0.2
    max_val_images: int | None = 200
    augment: bool = True
    num_threads: int | None = 2
    init: str = "data"
    time_limit_min: float | None = None
    init_from: str | None = None
    quality_activation: str = "none"
    precision: str = "fp32"
    select_by: str = "iou_accuracy"

    def __post_init__(self) -> None:
        if self.network not in NETWORKS:
            raise ValueError(f"network must be one of {sorted(NETWORKS)}, got {self.network!r}")
        check_quality_activation(self.quality_activation)
        for name in ("epochs", "batch_size"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)!r}")
        for name in ("batches_per_epoch", "max_val_images", "num_threads"):
            value = getattr(self, name)
            if value is not None and int(value) < 1:
                raise ValueError(f"{name} must be None or >= 1, got {value!r}")
        if self.init not in INITS:
            raise ValueError(f"init must be one of {list(INITS)}, got {self.init!r}")
        if self.time_limit_min is not None and not self.time_limit_min > 0:
            raise ValueError(f"time_limit_min must be None or > 0, got {self.time_limit_min!r}")
        check_precision(self.precision)
        if self.lr_schedule not in LR_SCHEDULES:
            raise ValueError(f"lr_schedule must be one of {list(LR_SCHEDULES)}, got {self.lr_schedule!r}")
        if self.select_by not in SELECTION_CRITERIA:
            raise ValueError(f"select_by must be one of {list(SELECTION_CRITERIA)}, got {self.select_by!r}")
        if not self.lr > 0:
            raise ValueError(f"lr must be > 0, got {self.lr!r}")
        if self.init_from is not None and Path(self.init_from).suffix != ".pt":
            raise ValueError(f"init_from must be a .pt checkpoint (with its .json card) or None, "
                             f"got {self.init_from!r}")
        if not Path(self.output).suffix == ".pt":
            raise ValueError(f"output must be a .pt path, got {self.output!r}")


@dataclass(frozen=True)
class EpochLog:
    """One line of ``metrics.jsonl``."""

    epoch: int
    train_loss: float
    train_losses: dict
    val_loss: float
    val_iou_accuracy: float
    val_images: int
    seconds: float
    lr: float


def _epoch_indices(n: int, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` indices over ``n`` images: whole shuffled passes, then part of one."""
    passes = -(-count // n)
    return np.concatenate([rng.permutation(n) for _ in range(passes)])[:count]


def _card(config: TrainConfig, train: GraspShardDataset, val: GraspShardDataset,
          train_paths, val_paths, metrics: dict) -> WeightCard:
    recipes = sorted({json.dumps(m.get("recipe"), sort_keys=True) for m in train.metadata})
    return WeightCard(
        network=config.network, input_size=train.image_size, source="trained",
        quality_activation=config.quality_activation,
        width_scale_px=train.width_scale_px,
        data={"recipes": [json.loads(r) for r in recipes],
              "data_seeds": sorted({m.get("seed") for m in train.metadata}, key=str),
              "train_shards": [Path(p).name for p in train_paths],
              "val_shards": [Path(p).name for p in val_paths],
              "train_images": len(train), "val_images": len(val),
              "held_out": "whole shards (scenes), seeded split"},
        training={k: v for k, v in asdict(config).items() if k not in ("output", "run_dir")},
        metrics=metrics)


def train(config: TrainConfig) -> dict:
    """Train, checkpoint every epoch, keep the best by ``config.select_by``; a summary.

    Sets process-wide CPU state: torch's thread count and glibc's malloc retention
    (:func:`~mvp_tasks.perception.runtime.retain_freed_memory`), so run it in its own process.
    """
    if config.num_threads is not None:
        torch.set_num_threads(int(config.num_threads))
    retain_freed_memory(use_mmap=False)  # ~40 % less CPU per step: no page-fault churn
    torch.manual_seed(config.seed)
    rng = np.random.default_rng(config.seed)
    run_dir = Path(config.run_dir)
    (run_dir / "checkpoints").mkdir(parents=True, exist_ok=True)

    train_paths, val_paths = split_shards(list_shards(config.data_dir), config.val_fraction,
                                          config.seed)
    train_data = GraspShardDataset(train_paths, augment=config.augment, seed=config.seed)
    val_data = GraspShardDataset(val_paths, augment=False)
    val_idx, test_idx = validation_split(len(val_data), config.max_val_images, rng)  # rng's first draw
    log.info("train: %d images in %d shards; held out: %d images in %d shards (%d score epochs, "
             "%d test the best)", len(train_data), len(train_paths), len(val_data),
             len(val_paths), len(val_idx), len(test_idx))

    net = build_network(config.network, config.quality_activation).to(memory_format=torch.channels_last)
    if config.init_from is not None:
        parent, parent_card = load_weights(config.init_from)
        check_continuation(config, parent_card, [Path(p).name for p in val_paths])
        net.load_state_dict(parent.state_dict())
        log.info("going on from %s (epoch %s of its run)", config.init_from,
                 parent_card.metrics.get("epoch"))
    elif config.init == "data":
        first = _epoch_indices(len(train_data), 4 * config.batch_size, np.random.default_rng(config.seed))
        items = [train_data[int(i)] for i in first]
        x0 = torch.stack([x for x, _ in items]).contiguous(memory_format=torch.channels_last)
        log.info("data-dependent init: hidden layers divided by %s",
                 ", ".join(f"{f:.3g}" for f in scale_to_data(net, x0)))
        if config.quality_activation == "sigmoid":
            y0 = torch.stack([y[0] for _, y in items])
            log.info("quality head bias: %.3f (the log-odds of the %.4f positive pixels)",
                     init_quality_prior(net, float(y0.mean())), float(y0.mean()))
    net.train()
    optimiser = torch.optim.Adam(net.parameters(), lr=config.lr)
    per_epoch = (config.batches_per_epoch * config.batch_size if config.batches_per_epoch
                 else len(train_data))
    steps_per_epoch = -(-per_epoch // config.batch_size)
    total_steps, step = config.epochs * steps_per_epoch, 0
    best: dict | None = None
    metrics_path = run_dir / "metrics.jsonl"
    metrics_path.write_text("")
    started = time.perf_counter()
    for epoch in range(1, config.epochs + 1):
        t0 = time.perf_counter()
        train_data.set_epoch(epoch)
        order = _epoch_indices(len(train_data), per_epoch, rng)
        sums = dict.fromkeys(OUTPUT_CHANNELS, 0.0)
        # in the process (the augmentation's stream is the dataset's), batches in ``order``'s order
        for x, y in DataLoader(train_data, batch_size=config.batch_size, sampler=order.tolist()):
            x = x.contiguous(memory_format=torch.channels_last)
            with autocast(config.precision):
                out = net(x)
            terms = loss_terms(out.float(), y, config.positive_weight, config.quality_activation)
            loss = sum(terms.values())
            for group in optimiser.param_groups:
                group["lr"] = learning_rate(config, step, total_steps)
            optimiser.zero_grad(set_to_none=True)
            loss.backward()
            optimiser.step()
            step += 1
            for name, value in terms.items():
                sums[name] += value.detach().item() * len(x)
        train_losses = {k: v / len(order) for k, v in sums.items()}
        val_loss, val_acc, scored = evaluate(net, val_data, val_idx, config.batch_size)
        entry = EpochLog(epoch, sum(train_losses.values()), train_losses, val_loss, val_acc,
                         scored, time.perf_counter() - t0, optimiser.param_groups[0]["lr"])
        with metrics_path.open("a") as f:
            f.write(json.dumps(asdict(entry)) + "\n")
        log.info("epoch %d/%d: train loss %.4f, val loss %.4f, val IoU-accuracy %.3f (%d images), "
                 "%.0f s", epoch, config.epochs, entry.train_loss, val_loss, val_acc, scored,
                 entry.seconds)
        metrics = {"epoch": epoch, "val_iou_accuracy": val_acc, "val_loss": val_loss,
                   "train_loss": entry.train_loss, "val_images_scored": scored}
        card = _card(config, train_data, val_data, train_paths, val_paths, metrics)
        save_weights(net, run_dir / "checkpoints" / f"epoch_{epoch:03d}.pt", card)
        score = selection_score(config.select_by, val_acc, val_loss)
        if best is None or score > best["score"]:
            best = {"score": score, "metrics": metrics, "card": card,
                    "state": {k: v.detach().clone() for k, v in net.state_dict().items()}}
            save_weights(net, config.output, card)
        if (config.time_limit_min is not None
                and time.perf_counter() - started > 60.0 * config.time_limit_min):
            log.info("time limit of %.0f min reached after epoch %d", config.time_limit_min, epoch)
            break
    if len(test_idx):
        net.load_state_dict(best["state"])
        metrics = {**best["metrics"], **held_out_metrics(net, val_data, test_idx, config.batch_size)}
        log.info("best (epoch %d) on the %d held-out images no epoch was scored on: IoU-accuracy "
                 "%.3f (%d labelled)", metrics["epoch"], len(test_idx),
                 metrics["test_iou_accuracy"], metrics["test_images_scored"])
        save_weights(net, config.output, replace(best["card"], metrics=metrics))
        best["metrics"] = metrics
    return {"output": str(config.output), "metrics_jsonl": str(metrics_path), **best["metrics"]}


def check_continuation(config: TrainConfig, parent: WeightCard, held_out: list[str]) -> None:
    """ValueError unless ``parent`` (the card of ``init_from``) is ``config.network`` and
    trained on none of the shards this run holds out (else its test figures would be seen
    data)."""
    if parent.network != config.network:
        raise ValueError(f"init_from: {config.init_from} is a {parent.network!r} checkpoint, but "
                         f"network={config.network!r}")
    if parent.quality_activation != config.quality_activation:
        raise ValueError(f"init_from: {config.init_from} has quality_activation="
                         f"{parent.quality_activation!r}, but quality_activation="
                         f"{config.quality_activation!r}")
    seen = sorted(set(parent.data.get("train_shards", [])) & set(held_out))
    if seen:
        raise ValueError(f"init_from: {config.init_from} was trained on {len(seen)} of this run's "
                         f"held-out shards (e.g. {seen[0]}); use the same data_dir, seed and "
                         f"val_fraction as its run")


