"""The mean of a run's epoch checkpoints: stochastic weight averaging (SWA; Izmailov et al.,
UAI 2018).

SGD at a small learning rate circles the bottom of a basin; the mean of the weights it
visits lies nearer the centre than any single epoch, and it needs no noisy choice of "the
best epoch" on a few hundred selection images. Batch norm's running statistics of the mean
weights are not the mean of the statistics, so they are estimated afresh on training images
(:func:`torch.optim.swa_utils.update_bn`: a cumulative average over the batches).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np
import torch
from torch import nn

from mvp_tasks.perception.train.dataset import GraspShardDataset
from mvp_tasks.perception.weights import WeightCard, load_weights


def average_state_dicts(states: Sequence[dict[str, torch.Tensor]]) -> dict[str, torch.Tensor]:
    """The element-wise mean of ``states`` (same keys and shapes), accumulated in float64.

    Integer entries (batch norm's ``num_batches_tracked``) are taken from the last state.
    """
    if not states:
        raise ValueError("average_state_dicts: states must hold at least one state dict, got 0")
    keys = list(states[-1])
    for k, state in enumerate(states):
        if list(state) != keys:
            raise ValueError(f"average_state_dicts: state {k} has keys {sorted(state)[:3]}..., "
                             f"not those of the last state ({sorted(keys)[:3]}...)")
    mean = {}
    for key in keys:
        last = states[-1][key]
        if not last.is_floating_point():
            mean[key] = last.clone()
            continue
        total = torch.zeros_like(last, dtype=torch.float64)
        for state in states:
            total += state[key].to(torch.float64)
        mean[key] = (total / len(states)).to(last.dtype)
    return mean


def training_batches(data: GraspShardDataset, batches: int, batch_size: int, seed: int
                     ) -> Iterator[torch.Tensor]:
    """``batches`` seeded random batches of ``data``'s inputs (channels-last, as training)."""
    rng = np.random.default_rng(seed)
    for _ in range(batches):
        items = [data[int(i)][0] for i in rng.integers(0, len(data), batch_size)]
        yield torch.stack(items).contiguous(memory_format=torch.channels_last)


def reestimate_batch_norm(net: nn.Module, batches: Iterator[torch.Tensor]) -> int:
    """Replace ``net``'s batch-norm running statistics by their cumulative average over
    ``batches`` (train-mode forwards, no gradients); ``net`` is left in eval mode. Returns the
    number of batch-norm layers."""
    layers = sum(isinstance(m, (nn.BatchNorm1d, nn.BatchNorm2d, nn.BatchNorm3d)) for m in net.modules())
    with torch.no_grad():
        torch.optim.swa_utils.update_bn(batches, net)
    net.eval()
    return layers


def average_checkpoints(paths: Sequence[str | Path], data: GraspShardDataset | None = None,
                        bn_batches: int = 200, batch_size: int = 8, seed: int = 0
                        ) -> tuple[nn.Module, WeightCard]:
    """The network whose weights are the mean of checkpoints ``paths`` (one run's epochs), its
    batch norm re-estimated on ``bn_batches`` seeded batches of ``data`` (the run's training
    images; None or 0 batches: the mean of the statistics), and the last checkpoint's card
    with ``training.averaged_epochs`` (each checkpoint's ``metrics.epoch``), ``bn_batches``
    and ``bn_seed`` added and no metrics.
    """
    if not paths:
        raise ValueError("average_checkpoints: paths must name at least one checkpoint, got 0")
    loaded = [load_weights(p) for p in paths]
    net, card = loaded[-1]
    for path, (_, other) in zip(paths, loaded):
        if (other.network, other.data.get("val_shards")) != (card.network, card.data.get("val_shards")):
            raise ValueError(f"average_checkpoints: {path} is not of the same run as {paths[-1]} "
                             f"(network {other.network!r}, or other held-out shards)")
    net.load_state_dict(average_state_dicts([m.state_dict() for m, _ in loaded]))
    if data is not None and bn_batches > 0:
        reestimate_batch_norm(net, training_batches(data, bn_batches, batch_size, seed))
    else:
        bn_batches = 0
    training = {**card.training, "averaged_epochs": [c.metrics.get("epoch") for _, c in loaded],
                "bn_batches": bn_batches, "bn_seed": seed}
    return net.eval(), replace(card, training=training, metrics={})
