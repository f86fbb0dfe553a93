"""Scoring a network on grasp shards: the loss and the rectangle IoU-accuracy of its top quality
peaks after the inference post-processing (GG-CNN, Morrison et al., RSS 2018, Sec. V), why its top
grasps miss, and the held-out images a run validates and tests on."""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numpy as np
import torch

from mvp_tasks.perception.preprocessing import PostprocessedMaps, invalid_mask, postprocess
from mvp_tasks.perception.train.dataset import GraspShardDataset
from mvp_tasks.perception.train.losses import loss_terms
from mvp_tasks.perception.train.targets import (
    GRASP_OUTCOMES,
    GraspRect,
    classify_grasp,
    detect_grasps,
    grasp_matches,
)
from mvp_tasks.perception.weights import WeightCard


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


def grasp_maps(raw: np.ndarray, data: GraspShardDataset, index: int) -> PostprocessedMaps:
    """Image ``index``'s grasp maps from its raw outputs (4, S, S), after GG-CNN's post-processing."""
    return postprocess(raw, invalid_mask(data.depth_m[index]), width_scale_px=data.width_scale_px)


def top_grasps(maps: PostprocessedMaps, num_peaks: int = 1, border_px: int | None = None) -> list[GraspRect]:
    """The best ``num_peaks`` grasps of post-processed ``maps``, best first (``border_px``:
    :func:`~.targets.detect_grasps`')."""
    return detect_grasps(maps.quality, maps.angle_rad, maps.width_px, num_peaks=num_peaks, border_px=border_px)


class _Scored(NamedTuple):
    """One labelled image's top grasps: by the authors' peak search, and (where asked) by the
    same search over the whole image, up to its border."""

    index: int
    labels: list[GraspRect]
    found: list[GraspRect]
    found_whole_image: list[GraspRect] | None


def _score(net: torch.nn.Module | None, data: GraspShardDataset, indices: np.ndarray, batch_size: int,
           num_peaks: int = 1, whole_image: bool = False) -> tuple[float, list[_Scored]]:
    """(mean loss over ``indices``, the best ``num_peaks`` grasps of each labelled image) in
    one forward pass."""
    losses, scored = [], []
    activation = getattr(net, "quality_activation", "none")
    for batch, out, y in _forward_batches(net, data, indices, batch_size):
        losses.append(float(sum(loss_terms(out, y, quality_activation=activation).values())) * len(batch))
        raw = out.contiguous().numpy()
        for k, i in enumerate(batch):
            labels = data.labels(i)
            if labels:
                maps = grasp_maps(raw[k], data, i)
                whole = top_grasps(maps, 1, border_px=0) if whole_image else None
                scored.append(_Scored(i, labels, top_grasps(maps, num_peaks), whole))
    return sum(losses) / max(len(indices), 1), scored


def evaluate(net: torch.nn.Module | None, data: GraspShardDataset, indices: np.ndarray,
             batch_size: int) -> tuple[float, float, int]:
    """(mean loss, IoU-accuracy, images scored) on unaugmented images ``indices``.

    The accuracy counts images with at least one label; the top grasp after GG-CNN's
    post-processing must match one of them (IoU > 0.25, angle within 30 degrees).
    """
    loss, scored = _score(net, data, indices, batch_size)
    hits = sum(bool(s.found) and grasp_matches(s.found[0], s.labels) for s in scored)
    return loss, (hits / len(scored) if scored else float("nan")), len(scored)


def _gripper_jaw_hit(data: GraspShardDataset, index: int, labels: list[GraspRect],
                     found: list[GraspRect]) -> bool:
    """Whether image ``index``'s top grasp ``found[0]``, drawn with the gripper's jaw at its own
    depth (:meth:`~.dataset.GraspShardDataset.gripper_jaw_px`), matches a label."""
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
    the camera), ``iou_accuracy_hand`` (the same, the peak searched up to the image's border:
    the figure scored as the labels are made, for this hand; None where the jaw is unknown),
    ``images`` (the labelled image indices), ``per_image`` (the top grasp's outcome of each)
    and ``per_image_hand`` (whether each hits by ``iou_accuracy_hand``'s rule; None where the
    jaw is unknown). ``outcomes["hit"] / len(images)`` is :func:`evaluate`'s IoU-accuracy.
    """
    loss, scored = _score(net, data, indices, batch_size, num_peaks, whole_image=True)
    images = [s.index for s in scored]
    per_image = [classify_grasp(s.found[0], s.labels) if s.found else "no_grasp" for s in scored]
    top_k_hits = sum(any(grasp_matches(g, s.labels) for g in s.found) for s in scored)
    label_jaw_hits = sum(bool(s.found) and grasp_matches(s.found[0], s.labels, jaw="label") for s in scored)
    jaw_known = all(data.knows_gripper_jaw(i) for i in images)
    gripper_jaw_hits = sum(_gripper_jaw_hit(data, s.index, s.labels, s.found) for s in scored) if jaw_known else None
    per_image_hand = ([_gripper_jaw_hit(data, s.index, s.labels, s.found_whole_image) for s in scored]
                      if jaw_known else None)
    counts = {name: per_image.count(name) for name in (*GRASP_OUTCOMES, "no_grasp")}
    share = (lambda hits: hits / len(images)) if images else (lambda hits: float("nan"))
    return {"loss": loss, "outcomes": counts, "top_k": num_peaks,
            "top_k_accuracy": share(top_k_hits), "iou_accuracy_label_jaw": share(label_jaw_hits),
            "iou_accuracy_gripper_jaw": None if gripper_jaw_hits is None else share(gripper_jaw_hits),
            "iou_accuracy_hand": None if per_image_hand is None else share(sum(per_image_hand)),
            "images": images, "per_image": per_image, "per_image_hand": per_image_hand}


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
