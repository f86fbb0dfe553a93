"""Training GG-CNN on grasp shards: the loop behind ``scripts/train_ggcnn.py``.

As GG-CNN (Morrison et al., RSS 2018, Sec. IV-C): the loss is the sum of the mean squared
errors of the four outputs (Q, cos 2phi, sin 2phi, width / 150), optimised with Adam; an
epoch is a fixed number of batches (the authors' ``batches_per_epoch``) so its cost does
not grow with the data. With ``quality_activation="sigmoid"`` the quality term is a log-loss
instead (:func:`loss_terms`). Validation uses held-out *shards* (whole scenes) and reports the
loss and the rectangle IoU-accuracy of the top quality peak, computed after the same
post-processing as at inference.
"""

from __future__ import annotations

import json
import logging
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from mvp_tasks.perception.networks import (
    NETWORKS,
    OUTPUT_CHANNELS,
    build_network,
    check_quality_activation,
)
from mvp_tasks.perception.preprocessing import invalid_mask, postprocess
from mvp_tasks.perception.runtime import autocast, check_precision, retain_freed_memory
from mvp_tasks.perception.train.dataset import GraspShardDataset, list_shards, split_shards
from mvp_tasks.perception.train.targets import (
    GRASP_OUTCOMES,
    GraspRect,
    classify_grasp,
    detect_grasps,
    grasp_matches,
)
from mvp_tasks.perception.weights import WeightCard, load_weights, save_weights

log = logging.getLogger(__name__)


#: Learning-rate schedules: Adam at ``lr`` throughout (the authors'), or a per-step cosine decay
#: from ``lr`` to 1 % of it over all ``epochs`` (Loshchilov and Hutter, SGDR, ICLR 2017).
LR_SCHEDULES = ("constant", "cosine")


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
    positive_weight: float = 1.0
    val_fraction: float = 0.2
    max_val_images: int | None = 200
    augment: bool = True
    num_threads: int | None = 2
    init: str = "data"
    time_limit_min: float | None = None
    init_from: str | None = None
    quality_activation: str = "none"
    precision: str = "fp32"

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


def loss_terms(pred: torch.Tensor, target: torch.Tensor, positive_weight: float = 1.0,
               quality_activation: str = "none") -> dict[str, torch.Tensor]:
    """GG-CNN's loss: one mean squared error per output channel.

    ``positive_weight`` > 1 weighs the pixels inside labelled grasps (target quality 1)
    that much more than the rest (1: GG-CNN's plain MSE). In cluttered bins only ~3 % of
    pixels are positive and plain MSE sits for thousands of steps at the all-zero map.
    The weighted MSE's optimum quality is w p / (1 + (w - 1) p) for a pixel that is a grasp
    with probability p: it crowds the likely grasps near 1, and a linear head overshoots 1.

    ``quality_activation="sigmoid"``: ``pred``'s quality is a probability and its term is
    the unweighted binary cross-entropy (log-loss), whose optimum is p itself; the other
    three terms stay as above.
    """
    if positive_weight == 1.0:
        terms = {name: F.mse_loss(pred[:, i], target[:, i]) for i, name in enumerate(OUTPUT_CHANNELS)}
    else:
        weight = 1.0 + (positive_weight - 1.0) * target[:, 0]
        weight = weight / weight.mean()
        terms = {name: (weight * (pred[:, i] - target[:, i]) ** 2).mean()
                 for i, name in enumerate(OUTPUT_CHANNELS)}
    if quality_activation == "sigmoid":
        terms["quality"] = F.binary_cross_entropy(pred[:, 0].clamp(1e-6, 1 - 1e-6), target[:, 0])
    return terms


def init_quality_prior(net: torch.nn.Module, positive_fraction: float) -> float:
    """Set the quality head's bias to the log-odds of ``positive_fraction`` (a sigmoid head
    then starts at the base rate, as RetinaNet's prior init: Lin et al., ICCV 2017); the bias."""
    p = float(np.clip(positive_fraction, 1e-4, 0.5))
    bias = float(np.log(p / (1.0 - p)))
    heads = [m for m in net.heads.modules() if isinstance(m, torch.nn.Conv2d)]
    with torch.no_grad():
        heads[0].bias[0] = bias
    return bias


def _epoch_indices(n: int, count: int, rng: np.random.Generator) -> np.ndarray:
    """``count`` indices over ``n`` images: whole shuffled passes, then part of one."""
    passes = -(-count // n)
    return np.concatenate([rng.permutation(n) for _ in range(passes)])[:count]


def _forward_batches(net: torch.nn.Module | None, data: GraspShardDataset, indices: np.ndarray,
                     batch_size: int):
    """Yield (image indices, raw float32 outputs (B, 4, S, S) tensor, targets tensor) on
    unaugmented images ``indices``, with ``net`` in eval mode and no gradients; training mode
    after. The forward runs in float32 unless the caller is in a bfloat16 ``autocast``.
    ``net=None``: the targets stand in for the outputs, which scores the labels themselves
    (the metric's ceiling on these images: a network that reproduced its targets exactly)."""
    if net is not None:
        net.eval()
    try:
        with torch.inference_mode():
            for start in range(0, len(indices), batch_size):
                batch = [int(i) for i in indices[start:start + batch_size]]
                items = [data[i] for i in batch]
                y = torch.stack([it[1] for it in items])
                if net is None:
                    yield batch, y, y
                    continue
                x = torch.stack([it[0] for it in items]).contiguous(memory_format=torch.channels_last)
                yield batch, net(x).float(), y
    finally:
        if net is not None:
            net.train()


def top_grasps(raw: np.ndarray, data: GraspShardDataset, index: int, num_peaks: int = 1) -> list[GraspRect]:
    """The best ``num_peaks`` grasps of image ``index`` from its raw outputs (4, S, S), after
    GG-CNN's post-processing, best first."""
    maps = postprocess(raw, invalid_mask(data.depth_m[index]), width_scale_px=data.width_scale_px)
    return detect_grasps(maps.quality, maps.angle_rad, maps.width_px, num_peaks=num_peaks)


def _score(net: torch.nn.Module | None, data: GraspShardDataset, indices: np.ndarray, batch_size: int,
           num_peaks: int = 1) -> tuple[float, list[tuple[int, list[GraspRect], list[GraspRect]]]]:
    """(mean loss over ``indices``, (index, labels, best ``num_peaks`` grasps) of each labelled
    image) in one forward pass."""
    losses, scored = [], []
    activation = getattr(net, "quality_activation", "none")
    for batch, out, y in _forward_batches(net, data, indices, batch_size):
        losses.append(float(sum(loss_terms(out, y, quality_activation=activation).values())) * len(batch))
        raw = out.contiguous().numpy()
        for k, i in enumerate(batch):
            labels = data.labels(i)
            if labels:
                scored.append((i, labels, top_grasps(raw[k], data, i, num_peaks)))
    return sum(losses) / max(len(indices), 1), scored


def evaluate(net: torch.nn.Module | None, data: GraspShardDataset, indices: np.ndarray,
             batch_size: int) -> tuple[float, float, int]:
    """(mean loss, IoU-accuracy, images scored) on unaugmented images ``indices``.

    The accuracy counts images with at least one label; the top grasp after GG-CNN's
    post-processing must match one of them (IoU > 0.25, angle within 30 degrees).
    """
    loss, scored = _score(net, data, indices, batch_size)
    hits = sum(bool(found) and grasp_matches(found[0], labels) for _, labels, found in scored)
    return loss, (hits / len(scored) if scored else float("nan")), len(scored)


def _gripper_jaw_hit(data: GraspShardDataset, index: int, labels: list[GraspRect],
                     found: list[GraspRect]) -> bool:
    """Whether image ``index``'s top grasp, drawn with the gripper's jaw at its own depth
    (:meth:`~.dataset.GraspShardDataset.gripper_jaw_px`), matches a label."""
    if not found:
        return False
    top = found[0]
    jaw = data.gripper_jaw_px(index, top.center_row, top.center_col)
    return grasp_matches(replace(top, length_px=jaw), labels)


def miss_breakdown(net: torch.nn.Module | None, data: GraspShardDataset, indices: np.ndarray, batch_size: int,
                   num_peaks: int = 5) -> dict:
    """Why the top grasps miss, on the labelled images among ``indices`` (one forward pass;
    ``net=None`` scores the target maps instead, see :func:`_forward_batches`).

    Returns ``loss`` (:func:`evaluate`'s), ``outcomes``
    (:data:`~mvp_tasks.perception.train.targets.GRASP_OUTCOMES` -> count; ``no_grasp`` for images
    with no peak over the threshold), ``top_k_accuracy`` (some of the best ``num_peaks``
    grasps matches), ``iou_accuracy_label_jaw`` (the top grasp scored with the labels' jaw,
    ``grasp_matches(..., jaw="label")``), ``iou_accuracy_gripper_jaw`` (the top grasp drawn
    with the gripper's jaw at its own depth, as the labels are drawn:
    :meth:`~.dataset.GraspShardDataset.gripper_jaw_px`; None where the shards do not record
    the camera), ``images`` (the labelled image indices) and
    ``per_image`` (the top grasp's outcome of each). ``outcomes["hit"] / len(images)`` is
    :func:`evaluate`'s IoU-accuracy.
    """
    loss, scored = _score(net, data, indices, batch_size, num_peaks)
    images = [i for i, _, _ in scored]
    per_image = [classify_grasp(found[0], labels) if found else "no_grasp" for _, labels, found in scored]
    top_k_hits = sum(any(grasp_matches(g, labels) for g in found) for _, labels, found in scored)
    label_jaw_hits = sum(bool(found) and grasp_matches(found[0], labels, jaw="label")
                         for _, labels, found in scored)
    gripper_jaw_hits = (sum(_gripper_jaw_hit(data, i, labels, found) for i, labels, found in scored)
                        if all(data.knows_gripper_jaw(i) for i in images) else None)
    counts = {name: per_image.count(name) for name in (*GRASP_OUTCOMES, "no_grasp")}
    share = (lambda hits: hits / len(images)) if images else (lambda hits: float("nan"))
    return {"loss": loss, "outcomes": counts, "top_k": num_peaks,
            "top_k_accuracy": share(top_k_hits), "iou_accuracy_label_jaw": share(label_jaw_hits),
            "iou_accuracy_gripper_jaw": None if gripper_jaw_hits is None else share(gripper_jaw_hits),
            "images": images, "per_image": per_image}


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
    """Train, checkpoint every epoch, keep the best by validation IoU-accuracy; a summary.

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
        for start in range(0, len(order), config.batch_size):
            items = [train_data[int(i)] for i in order[start:start + config.batch_size]]
            x = torch.stack([it[0] for it in items]).contiguous(memory_format=torch.channels_last)
            y = torch.stack([it[1] for it in items])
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
                sums[name] += value.detach().item() * len(items)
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
        score = (-np.inf if np.isnan(val_acc) else val_acc, -val_loss)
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


def validation_split(n: int, max_val_images: int | None, rng: np.random.Generator
                     ) -> tuple[np.ndarray, np.ndarray]:
    """(scored every epoch, test) indices of ``n`` held-out images.

    With ``max_val_images`` < n, a seeded subset is scored every epoch (and picks the best
    checkpoint); the rest test that best checkpoint once, free of the selection's bias.
    """
    if max_val_images is None or n <= max_val_images:
        return np.arange(n), np.zeros(0, np.int64)
    val_idx = np.sort(rng.choice(n, max_val_images, replace=False))
    return val_idx, np.setdiff1d(np.arange(n), val_idx)


def card_validation_split(card: WeightCard, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(selection, test) indices of the ``n`` held-out images of ``card``'s run, as its
    :func:`train` drew them: :func:`validation_split` is the first draw of the run's seeded
    generator."""
    return validation_split(n, card.training.get("max_val_images"),
                            np.random.default_rng(card.training.get("seed", 0)))


def held_out_metrics(net: torch.nn.Module | None, data: GraspShardDataset, indices: np.ndarray,
                     batch_size: int, prefix: str = "test") -> dict:
    """Card metrics of ``net`` on images ``indices``: ``<prefix>_loss``, ``_iou_accuracy``,
    ``_images_scored`` (the labelled ones)."""
    return card_metrics(prefix, *evaluate(net, data, indices, batch_size))


def card_metrics(prefix: str, loss: float, accuracy: float, scored: int) -> dict:
    """``{<prefix>_loss, <prefix>_iou_accuracy, <prefix>_images_scored}``."""
    return {f"{prefix}_loss": loss, f"{prefix}_iou_accuracy": accuracy, f"{prefix}_images_scored": scored}
