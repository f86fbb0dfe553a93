"""scripts/train_ggcnn.py end to end on tiny synthetic shards (1 epoch, a few images)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mvp_tasks.perception.networks import build_network
from mvp_tasks.perception.train.dataset import write_shard
from mvp_tasks.perception.train.training import TrainConfig, hidden_layers, scale_to_data

REPO = Path(__file__).resolve().parents[2]
SIZE = 96  # a multiple of 12, small so the test takes seconds


def _box_scene(rng: np.random.Generator, size: int = SIZE):
    """A plane at 0.5 m with one box; a grasp across the box's short side."""
    depth = np.full((size, size), 0.5, np.float32)
    r, c = rng.integers(30, size - 30, 2)
    half_l, half_w = rng.integers(8, 14), rng.integers(3, 6)
    if rng.random() < 0.5:
        depth[r - half_w:r + half_w, c - half_l:c + half_l] = 0.45
        angle = np.pi / 2  # finger axis along the rows, across the short side
    else:
        depth[r - half_l:r + half_l, c - half_w:c + half_w] = 0.45
        angle = 0.0
    depth[rng.random(depth.shape) < 0.02] = np.nan
    grasp = [r, c, angle, 2 * half_w + 8, 6]
    return depth, grasp


def _write_shards(folder: Path, shards: int = 3, images: int = 3) -> None:
    rng = np.random.default_rng(0)
    for s in range(shards):
        depths, grasps = [], []
        for i in range(images):
            d, g = _box_scene(rng)
            depths.append(d)
            grasps.append([i, *g])
        write_shard(folder / f"scene_{s:03d}.npz", np.stack(depths), np.array(grasps, np.float32),
                    {"seed": s, "recipe": {"generator": "test box on a plane"}})


def test_train_config_validates_fields(tmp_path):
    with pytest.raises(ValueError, match="network must be one of"):
        TrainConfig(data_dir="d", output="o.pt", run_dir="r", network="vgg")
    with pytest.raises(ValueError, match="epochs must be >= 1"):
        TrainConfig(data_dir="d", output="o.pt", run_dir="r", epochs=0)
    with pytest.raises(ValueError, match="output must be a .pt"):
        TrainConfig(data_dir="d", output="o.ckpt", run_dir="r")
    with pytest.raises(ValueError, match=r"init must be one of \['data', 'glorot'\], got 'lsuv'"):
        TrainConfig(data_dir="d", output="o.pt", run_dir="r", init="lsuv")
    with pytest.raises(ValueError, match=r"lr_schedule must be one of \['constant', 'cosine'\], got 'step'"):
        TrainConfig(data_dir="d", output="o.pt", run_dir="r", lr_schedule="step")
    with pytest.raises(ValueError, match="time_limit_min must be None or > 0, got 0"):
        TrainConfig(data_dir="d", output="o.pt", run_dir="r", time_limit_min=0)
    with pytest.raises(ValueError, match=r"select_by must be one of \['iou_accuracy', 'loss'\], got 'hits'"):
        TrainConfig(data_dir="d", output="o.pt", run_dir="r", select_by="hits")


@pytest.mark.parametrize("name", ["ggcnn", "ggcnn2"])
def test_scale_to_data_gives_unit_spread_layers_and_small_heads(name):
    torch = pytest.importorskip("torch")
    torch.manual_seed(0)
    net = build_network(name)
    x = torch.from_numpy(np.random.default_rng(0).normal(0, 0.03, (4, 1, 96, 96)).astype(np.float32))
    layers = hidden_layers(net)
    assert net.heads not in layers and len(layers) == (6 if name == "ggcnn" else 8)
    factors = scale_to_data(net, x)
    assert len(factors) == len(layers) + 1 and factors[0] < 0.1  # input spread 0.03: grown ~30x
    seen = {}
    def record(module, _inputs, output):
        seen[module] = float(output.std())

    hooks = [m.register_forward_hook(record) for m in layers]
    with torch.no_grad():
        out = net(x)
    for h in hooks:
        h.remove()
    assert [seen[m] for m in layers] == pytest.approx([1.0] * len(layers), rel=1e-4)
    assert float(out.std()) == pytest.approx(0.1, rel=1e-4)
    with pytest.raises(ValueError, match="output spread is 0.0"):
        scale_to_data(build_network(name), torch.zeros(1, 1, 96, 96))


def test_train_ggcnn_script_end_to_end(tmp_path):
    data = tmp_path / "shards"
    _write_shards(data)
    best = tmp_path / "best" / "ggcnn_test.pt"
    run_dir = tmp_path / "run"
    cmd = [sys.executable, str(REPO / "scripts" / "train_ggcnn.py"), f"data_dir={data}",
           f"output={best}", f"hydra.run.dir={run_dir}", "batch_size=2",
           "batches_per_epoch=2", "val_fraction=0.34", "num_threads=1", "seed=3",
           "epochs=5", "time_limit_min=0.0001",  # the time limit stops it after epoch 1
           "max_val_images=2", "lr_schedule=cosine",  # 2 of the 3 held-out images pick the best, 1 tests it
           "quality_activation=sigmoid", "precision=bf16"]
    done = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]

    lines = (run_dir / "metrics.jsonl").read_text().splitlines()
    assert len(lines) == 1
    entry = json.loads(lines[0])
    assert entry["epoch"] == 1 and np.isfinite(entry["train_loss"]) and np.isfinite(entry["val_loss"])
    assert 0.0 <= entry["val_iou_accuracy"] <= 1.0 and entry["val_images"] == 2
    assert set(entry["train_losses"]) == {"quality", "cos2phi", "sin2phi", "width"}
    assert (run_dir / "checkpoints" / "epoch_001.pt").is_file()
    assert (run_dir / "checkpoints" / "epoch_001.json").is_file()

    card = json.loads(best.with_suffix(".json").read_text())
    assert card["network"] == "resunet" and card["input_size"] == SIZE
    assert card["quality_activation"] == "sigmoid"
    assert card["data"]["recipes"] == [{"generator": "test box on a plane"}]
    assert len(card["data"]["val_shards"]) == 1 and len(card["data"]["train_shards"]) == 2
    assert not set(card["data"]["val_shards"]) & set(card["data"]["train_shards"])
    assert card["training"]["seed"] == 3 and card["metrics"]["epoch"] == 1
    assert card["training"]["precision"] == "bf16"
    assert card["metrics"]["test_images_scored"] == 1
    assert card["metrics"]["test_iou_accuracy"] in (0.0, 1.0)

    # scripts/eval_ggcnn.py re-derives the same test images from the card, and scores them alike
    evaluate = [sys.executable, str(REPO / "scripts" / "eval_ggcnn.py"), f"data_dir={data}",
                f"weights={best}", "threads=1"]
    done = subprocess.run(evaluate, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    figures = json.loads(done.stdout)
    assert figures["test_images_scored"] == 1 and figures["images_evaluated"] == 1
    assert figures["test_iou_accuracy"] == card["metrics"]["test_iou_accuracy"]
    assert figures["test_loss"] == pytest.approx(card["metrics"]["test_loss"], rel=1e-6)
    done = subprocess.run(evaluate + ["images=all", "breakdown=true"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    figures = json.loads(done.stdout)
    assert figures["all_images_scored"] == 9
    outcomes = figures["breakdown"]["outcomes"]  # every labelled image once; hits = the accuracy
    assert sum(outcomes.values()) == 9
    plain = subprocess.run(evaluate + ["images=all"], capture_output=True, text=True, timeout=300)
    assert plain.returncode == 0, plain.stderr[-3000:]
    plain = json.loads(plain.stdout)  # the one-pass breakdown gives evaluate's figures
    assert outcomes["hit"] / 9 == pytest.approx(plain["all_iou_accuracy"])
    assert figures["all_iou_accuracy"] == pytest.approx(plain["all_iou_accuracy"])
    assert figures["all_loss"] == pytest.approx(plain["all_loss"], rel=1e-6)
    assert figures["breakdown"]["top_k_accuracy"] >= figures["all_iou_accuracy"]
    assert 0.0 <= figures["breakdown"]["iou_accuracy_label_jaw"] <= 1.0
    assert figures["breakdown"]["iou_accuracy_gripper_jaw"] is None  # these shards record no camera
    done = subprocess.run(evaluate + ["images=val", "write_card=true"], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 2 and "write_card=true records test figures" in done.stderr
    # oracle=true scores the target maps: every box's own label is found, the network is not run
    done = subprocess.run(evaluate + ["images=all", "breakdown=true", "oracle=true"], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    ceiling = json.loads(done.stdout)
    assert ceiling["scored"] == "target maps (oracle=true)" and "all_loss" not in ceiling
    assert ceiling["all_images_scored"] == 9 and ceiling["all_iou_accuracy"] == 1.0
    assert ceiling["breakdown"]["outcomes"]["hit"] == 9
    assert figures["scored"] == "network outputs"
    # written to the card, the labels' ceiling goes in beside the network's figures, not over them
    done = subprocess.run(evaluate + ["oracle=true", "write_card=true"], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    written = json.loads(best.with_suffix(".json").read_text())["metrics"]
    assert written["test_label_ceiling_iou_accuracy"] == 1.0
    assert written["test_iou_accuracy"] == card["metrics"]["test_iou_accuracy"]

    # scripts/average_checkpoints.py: the mean of the run's epochs, scored as training scores
    average = [sys.executable, str(REPO / "scripts" / "average_checkpoints.py"), f"run_dir={run_dir}",
               "threads=1", "bn_batches=2"]
    mean_path = tmp_path / "mean.pt"
    done = subprocess.run(average + ["epochs=1-9", f"output={mean_path}"], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    summary = json.loads(done.stdout)
    assert summary["checkpoints"] == 1 and summary["test_images_scored"] == 1
    assert summary["val_images_scored"] == 2 and summary["test_iou_accuracy"] in (0.0, 1.0)
    mean_card = json.loads(mean_path.with_suffix(".json").read_text())
    assert mean_card["training"]["averaged_epochs"] == [1] and mean_card["training"]["bn_batches"] == 2
    assert mean_card["metrics"]["test_loss"] == pytest.approx(summary["test_loss"])
    for bad, message in (("epochs=9-1", "FIRST <= LAST"), ("epochs=5-9", "no checkpoints")):
        done = subprocess.run(average + [bad, f"output={mean_path}"], capture_output=True, text=True,
                              timeout=300)
        assert done.returncode == 2 and message in done.stderr, done.stderr

    from mvp_tasks.perception.ggcnn import GGCNNPredictor

    predictor = GGCNNPredictor(weights=str(best), crop_size=SIZE, out_size=SIZE)
    depth, _ = _box_scene(np.random.default_rng(9))
    maps = predictor.predict(depth, np.array([[100.0, 0, 48], [0, 100.0, 48], [0, 0, 1]]))
    assert maps.quality.shape == (SIZE, SIZE) and np.all(np.isfinite(maps.quality))
    assert predictor.network.quality_activation == "sigmoid" and maps.quality.max() < 1.0


def test_validation_split_holds_a_test_set_back_from_model_selection():
    from mvp_tasks.perception.train.evaluation import validation_split

    val, test = validation_split(10, 4, np.random.default_rng(0))
    assert len(val) == 4 and len(test) == 6 and not set(val) & set(test)
    assert sorted([*val, *test]) == list(range(10))
    again, _ = validation_split(10, 4, np.random.default_rng(0))
    np.testing.assert_array_equal(val, again)
    val, test = validation_split(10, None, np.random.default_rng(0))
    assert list(val) == list(range(10)) and len(test) == 0


def test_cosine_learning_rate_decays_from_lr_to_one_percent():
    from mvp_tasks.perception.train.training import learning_rate

    cosine = TrainConfig(data_dir="d", output="o.pt", run_dir="r", lr=0.002, lr_schedule="cosine")
    assert learning_rate(cosine, 0, 100) == pytest.approx(0.002)
    assert learning_rate(cosine, 50, 100) == pytest.approx(0.5 * (0.002 + 0.00002))
    assert learning_rate(cosine, 100, 100) == pytest.approx(0.00002)
    rates = [learning_rate(cosine, s, 100) for s in range(101)]
    assert all(a > b for a, b in zip(rates, rates[1:]))
    constant = TrainConfig(data_dir="d", output="o.pt", run_dir="r", lr=0.002)
    assert {learning_rate(constant, s, 100) for s in (0, 50, 99)} == {0.002}


def test_training_is_reproducible_from_its_seed(tmp_path):
    torch = pytest.importorskip("torch")
    data = tmp_path / "shards"
    _write_shards(data)
    outputs = []
    for run in ("a", "b"):
        best = tmp_path / run / "best.pt"
        cmd = [sys.executable, str(REPO / "scripts" / "train_ggcnn.py"), f"data_dir={data}",
               f"output={best}", f"hydra.run.dir={tmp_path / run}", "epochs=2", "batch_size=2",
               "batches_per_epoch=2", "val_fraction=0.34", "num_threads=1", "lr_schedule=cosine"]
        done = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr[-3000:]
        outputs.append(torch.load(tmp_path / run / "checkpoints" / "epoch_002.pt", weights_only=True))
    a, b = outputs
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def test_selection_ranks_epochs_by_hits_or_by_loss():
    from mvp_tasks.perception.train.training import selection_score

    more_hits, lower_loss = (0.8, 0.20), (0.7, 0.10)
    assert selection_score("iou_accuracy", *more_hits) > selection_score("iou_accuracy", *lower_loss)
    assert selection_score("loss", *lower_loss) > selection_score("loss", *more_hits)
    assert selection_score("iou_accuracy", 0.7, 0.1) > selection_score("iou_accuracy", 0.7, 0.2)
    assert selection_score("iou_accuracy", float("nan"), 0.0) < selection_score("iou_accuracy", 0.0, 9.0)


def test_select_by_loss_keeps_the_epoch_of_the_lowest_validation_loss(tmp_path):
    pytest.importorskip("torch")
    data = tmp_path / "shards"
    _write_shards(data)
    cmd = [sys.executable, str(REPO / "scripts" / "train_ggcnn.py"), f"data_dir={data}",
           f"output={tmp_path / 'best.pt'}", f"hydra.run.dir={tmp_path}", "epochs=4", "batch_size=2",
           "batches_per_epoch=2", "val_fraction=0.34", "num_threads=1", "lr=0.01", "select_by=loss"]
    done = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-3000:]
    epochs = [json.loads(line) for line in (tmp_path / "metrics.jsonl").read_text().splitlines()]
    card = json.loads((tmp_path / "best.json").read_text())
    assert card["training"]["select_by"] == "loss"
    assert card["metrics"]["epoch"] == min(epochs, key=lambda e: e["val_loss"])["epoch"]


def test_init_from_goes_on_from_the_checkpoint_and_keeps_held_out_shards_held_out(tmp_path):
    torch = pytest.importorskip("torch")
    from mvp_tasks.perception.train.dataset import list_shards, split_shards

    data = tmp_path / "shards"
    _write_shards(data)
    common = [f"data_dir={data}", "epochs=1", "batch_size=2", "batches_per_epoch=2",
              "val_fraction=0.34", "num_threads=1",
              "network=ggcnn2"]  # no batch norm: a tiny step leaves every tensor in place

    def train(run: str, *extra: str) -> subprocess.CompletedProcess:
        cmd = [sys.executable, str(REPO / "scripts" / "train_ggcnn.py"), *common,
               f"output={tmp_path / run / 'best.pt'}", f"hydra.run.dir={tmp_path / run}", *extra]
        return subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=300)

    assert train("parent").returncode == 0
    parent = tmp_path / "parent" / "best.pt"
    done = train("child", f"init_from={parent}", "lr=1e-12")  # a step too small to move anything
    assert done.returncode == 0, done.stderr[-3000:]
    before = torch.load(parent, weights_only=True)
    after = torch.load(tmp_path / "child" / "checkpoints" / "epoch_001.pt", weights_only=True)
    assert all(torch.allclose(before[k], after[k], atol=1e-6) for k in before)
    card = json.loads((tmp_path / "child" / "best.json").read_text())
    assert card["training"]["init_from"] == str(parent)

    # a seed that holds out another shard would test the parent on what it was trained on
    held = split_shards(list_shards(data), 0.34, 0)[1]
    seed = next(s for s in range(1, 50) if split_shards(list_shards(data), 0.34, s)[1] != held)
    done = train("leaky", f"init_from={parent}", f"seed={seed}")
    assert done.returncode != 0 and "was trained on 1 of this run's held-out shards" in done.stderr


def test_sigmoid_quality_is_trained_by_log_loss_and_starts_at_the_base_rate():
    torch = pytest.importorskip("torch")
    from mvp_tasks.perception.train.losses import init_quality_prior, loss_terms

    g = torch.Generator().manual_seed(0)
    target = torch.zeros(2, 4, 8, 8)
    target[:, 0, 2:4, 2:5] = 1.0
    target[:, 1:3] = torch.rand(2, 2, 8, 8, generator=g) * target[:, :1]
    pred = torch.rand(2, 4, 8, 8, generator=g) * 0.98 + 0.01
    mse, bce = loss_terms(pred, target, 10.0), loss_terms(pred, target, 10.0, "sigmoid")
    p, t = pred[:, 0].double(), target[:, 0].double()
    expected = -(t * p.log() + (1 - t) * (1 - p).log()).mean()
    assert float(bce["quality"]) == pytest.approx(float(expected), rel=1e-5)
    assert all(torch.equal(mse[k], bce[k]) for k in ("cos2phi", "sin2phi", "width"))
    assert float(mse["quality"]) != pytest.approx(float(bce["quality"]))

    net = build_network("resunet", "sigmoid").eval()
    assert init_quality_prior(net, 0.03) == pytest.approx(np.log(0.03 / 0.97))
    with torch.no_grad():
        net.heads.weight.zero_()
        out = net(torch.zeros(1, 1, 30, 30))
    assert float(out[0, 0].mean()) == pytest.approx(0.03, rel=1e-5)
    with pytest.raises(ValueError, match="quality_activation must be one of"):
        TrainConfig(data_dir="d", output="o.pt", run_dir="r", quality_activation="softmax")
    with pytest.raises(ValueError, match=r"precision must be one of \['fp32', 'bf16'\], got 'fp16'"):
        TrainConfig(data_dir="d", output="o.pt", run_dir="r", precision="fp16")


def test_check_continuation_names_a_network_mismatch():
    from mvp_tasks.perception.train.training import check_continuation
    from mvp_tasks.perception.weights import WeightCard

    config = TrainConfig(data_dir="d", output="o.pt", run_dir="r", network="ggcnn", init_from="p.pt")
    with pytest.raises(ValueError, match="p.pt is a 'ggcnn2' checkpoint, but network='ggcnn'"):
        check_continuation(config, WeightCard(network="ggcnn2"), ["a.npz"])
    check_continuation(config, WeightCard(network="ggcnn", data={"train_shards": ["b.npz"]}), ["a.npz"])
    with pytest.raises(ValueError, match="has quality_activation='sigmoid', but quality_activation='none'"):
        check_continuation(config, WeightCard(network="ggcnn", quality_activation="sigmoid"), ["a.npz"])
    with pytest.raises(ValueError, match="init_from must be a .pt checkpoint"):
        TrainConfig(data_dir="d", output="o.pt", run_dir="r", init_from="x.hdf5")
