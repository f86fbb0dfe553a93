"""GG-CNN's training loss (Morrison et al., RSS 2018, Sec. IV-C): the mean squared errors of the four
outputs, or a log-loss on quality for a sigmoid quality head; and the quality head's prior."""

from __future__ import annotations

import numpy as np
import torch
import torch.nn.functional as F

from mvp_tasks.perception.networks import (
    OUTPUT_CHANNELS,
)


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
