"""Checkpoint averaging (SWA): exact means, batch-norm re-estimation, cards."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from mvp_tasks.perception.networks import build_network  # noqa: E402
from mvp_tasks.perception.train.averaging import (  # noqa: E402
    average_checkpoints,
    average_state_dicts,
    reestimate_batch_norm,
)
from mvp_tasks.perception.weights import WeightCard, load_weights, save_weights  # noqa: E402


def _random_net(seed: int):
    torch.manual_seed(seed)
    net = build_network("resunet", "sigmoid")
    with torch.no_grad():
        for m in net.modules():
            if isinstance(m, torch.nn.BatchNorm2d):  # batch norm statistics differ too
                m.running_mean.normal_()
                m.running_var.uniform_(0.5, 2.0)
                m.num_batches_tracked.fill_(seed)
    return net


def test_average_state_dicts_is_the_exact_mean_and_keeps_the_last_counters():
    states = [_random_net(s).state_dict() for s in (1, 2, 3)]
    mean = average_state_dicts(states)
    assert list(mean) == list(states[0])
    for key, value in mean.items():
        if value.is_floating_point():
            expected = (sum(s[key].double() for s in states) / 3).float()
            assert value.dtype == torch.float32
            torch.testing.assert_close(value, expected, rtol=0, atol=0)
        else:  # num_batches_tracked: the last state's
            assert int(value) == 3
    assert all(torch.equal(a, b) for a, b in zip(average_state_dicts(states[:1]).values(), states[0].values()))
    with pytest.raises(ValueError, match="at least one state dict, got 0"):
        average_state_dicts([])
    with pytest.raises(ValueError, match="state 0 has keys"):
        average_state_dicts([{"a": torch.zeros(1)}, states[0]])


def test_reestimate_batch_norm_is_the_cumulative_average_over_batches():
    net = torch.nn.Sequential(torch.nn.BatchNorm2d(2))
    rng = np.random.default_rng(0)
    batches = [torch.from_numpy(rng.normal(k, 1 + k, (4, 2, 5, 5)).astype(np.float32)) for k in range(3)]
    assert reestimate_batch_norm(net, iter(batches)) == 1
    bn = net[0]
    expected_mean = torch.stack([b.mean(dim=(0, 2, 3)) for b in batches]).mean(0)
    expected_var = torch.stack([b.transpose(0, 1).reshape(2, -1).var(dim=1, unbiased=True)
                                for b in batches]).mean(0)
    torch.testing.assert_close(bn.running_mean, expected_mean, rtol=1e-5, atol=1e-6)
    torch.testing.assert_close(bn.running_var, expected_var, rtol=1e-5, atol=1e-6)
    assert not net.training and bn.momentum == 0.1  # eval mode, its momentum given back


def test_average_checkpoints_averages_one_runs_epochs_and_records_them(tmp_path):
    data = {"val_shards": ["scene_002.npz"], "train_shards": ["scene_000.npz", "scene_001.npz"]}
    paths = []
    for epoch in (4, 5):
        card = WeightCard(network="resunet", quality_activation="sigmoid", data=data,
                          training={"seed": 0}, metrics={"epoch": epoch, "val_iou_accuracy": 0.5})
        paths.append(save_weights(_random_net(epoch), tmp_path / f"epoch_{epoch:03d}.pt", card))
    net, card = average_checkpoints(paths, data=None)
    nets = [load_weights(p)[0] for p in paths]
    weight = "heads.weight"
    expected = ((nets[0].state_dict()[weight].double() + nets[1].state_dict()[weight].double()) / 2).float()
    torch.testing.assert_close(net.state_dict()[weight], expected, rtol=0, atol=0)
    assert not net.training and net.quality_activation == "sigmoid"
    assert card.training == {"seed": 0, "averaged_epochs": [4, 5], "bn_batches": 0, "bn_seed": 0}
    assert card.metrics == {} and card.data == data  # the epochs' scores are not the mean's

    other = WeightCard(network="resunet", quality_activation="sigmoid",
                       data={**data, "val_shards": ["scene_000.npz"]}, metrics={"epoch": 6})
    stranger = save_weights(_random_net(6), tmp_path / "other.pt", other)
    with pytest.raises(ValueError, match="not of the same run"):
        average_checkpoints([paths[0], stranger])
    with pytest.raises(ValueError, match="at least one checkpoint, got 0"):
        average_checkpoints([])
