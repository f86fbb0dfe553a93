"""GG-CNN's layers and networks, the fast inference rewrite and the weight files."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from mvp_tasks.perception.ggcnn import (
    GGCNNPredictor,
)
from mvp_tasks.perception.layers import (
    SameConv2d,
    SameConvTranspose2d,
    SubPixelConvTranspose2d,
    same_padding,
)
from mvp_tasks.perception.networks import GGCNN, GGCNN2, ResUNet, build_network, inference_network
from mvp_tasks.perception.weights import WeightCard, load_weights, save_weights

REPO = Path(__file__).resolve().parents[2]


# --- layers and networks ------------------------------------------------------------------

def test_same_padding_is_keras_asymmetric():
    assert same_padding(300, 9, 3) == (3, 3)
    assert same_padding(100, 5, 2) == (1, 2)  # the odd pixel goes after
    assert same_padding(50, 3, 2) == (0, 1)
    assert same_padding(300, 2, 1) == (0, 1)


@pytest.mark.parametrize("size,kernel,stride", [(100, 5, 2), (50, 3, 2), (300, 2, 1), (31, 4, 3)])
def test_same_conv_matches_explicit_padding(size, kernel, stride):
    torch.manual_seed(1)
    conv = SameConv2d(3, 4, kernel, stride)
    x = torch.randn(2, 3, size, size)
    top, bottom = same_padding(size, kernel, stride)
    expected = torch.nn.functional.conv2d(torch.nn.functional.pad(x, (top, bottom, top, bottom)),
                                          conv.weight, conv.bias, stride)
    out = conv(x)
    assert out.shape[-1] == -(-size // stride)
    torch.testing.assert_close(out, expected)


@pytest.mark.parametrize("kernel,stride", [(3, 2), (5, 2), (9, 3), (4, 2), (2, 2), (7, 3), (1, 2)])
def test_transposed_conv_is_the_gradient_of_a_same_conv(kernel, stride):
    """Keras' 'same' Conv2DTranspose = the adjoint of a 'same' Conv2D with output n*s."""
    torch.manual_seed(2)
    layer = SameConvTranspose2d(3, 5, kernel, stride, bias=False)
    n = 7
    x = torch.randn(1, 3, n, n)
    y = layer(x)
    assert y.shape == (1, 5, n * stride, n * stride)
    # <conv(z), x> == <z, convT(x)> for the forward conv with TF 'same' padding
    z = torch.randn(1, 5, n * stride, n * stride)
    top, bottom = same_padding(n * stride, kernel, stride)
    conv_z = torch.nn.functional.conv2d(torch.nn.functional.pad(z, (top, bottom, top, bottom)),
                                        layer.weight, None, stride)
    assert conv_z.shape == x.shape
    torch.testing.assert_close((conv_z * x).sum(), (z * y).sum(), rtol=1e-5, atol=1e-4)


@pytest.mark.parametrize("kernel,stride", [(3, 2), (5, 2), (9, 3), (4, 2), (2, 2), (7, 3), (1, 2)])
def test_sub_pixel_rewrite_equals_the_transposed_conv(kernel, stride):
    torch.manual_seed(3)
    layer = SameConvTranspose2d(6, 4, kernel, stride)
    with torch.no_grad():
        layer.bias.uniform_(-1, 1)
    fast = SubPixelConvTranspose2d.from_transposed(layer)
    x = torch.randn(2, 6, 11, 13)
    with torch.no_grad():
        torch.testing.assert_close(fast(x), layer(x), rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("cls,size", [(GGCNN, 300), (GGCNN2, 300), (GGCNN, 120), (GGCNN2, 64),
                                      (ResUNet, 300), (ResUNet, 75)])
def test_network_output_shapes(cls, size):
    net = cls().eval()
    with torch.no_grad():
        out = net(torch.randn(2, 1, size, size))
    assert out.shape == (2, 4, size, size) and torch.isfinite(out).all()


def test_network_rejects_bad_input():
    with pytest.raises(ValueError, match="multiples of 12"):
        GGCNN()(torch.zeros(1, 1, 100, 100))
    with pytest.raises(ValueError, match=r"\(N, 1, H, W\)"):
        GGCNN()(torch.zeros(1, 2, 120, 120))
    with pytest.raises(ValueError, match="network must be one of"):
        build_network("resnet")


def test_fast_inference_network_equals_the_plain_network(net):
    fast = inference_network(net)
    x = torch.randn(2, 1, 300, 300)
    with torch.inference_mode():
        torch.testing.assert_close(fast(x), net(x), rtol=1e-5, atol=1e-6)
    assert not any(p.requires_grad for p in fast.parameters())
    g2 = GGCNN2().eval()
    with torch.inference_mode():
        torch.testing.assert_close(inference_network(g2)(x[:1, :, :64, :64]), g2(x[:1, :, :64, :64]))


def test_inference_network_folds_batch_norms_exactly():
    torch.manual_seed(5)
    net = ResUNet()
    for m in net.modules():  # non-trivial statistics and affine terms in every norm
        if isinstance(m, torch.nn.BatchNorm2d):
            m.running_mean.uniform_(-0.5, 0.5)
            m.running_var.uniform_(0.5, 2.0)
            torch.nn.init.uniform_(m.weight, 0.5, 1.5)
            torch.nn.init.uniform_(m.bias, -0.2, 0.2)
    net.eval()
    fast = inference_network(net)
    assert not any(isinstance(m, torch.nn.BatchNorm2d) for m in fast.modules())
    assert any(isinstance(m, torch.nn.BatchNorm2d) for m in net.modules())  # a copy: net kept
    x = torch.randn(2, 1, 150, 150)
    with torch.inference_mode():
        torch.testing.assert_close(fast(x.contiguous(memory_format=torch.channels_last)), net(x),
                                   rtol=1e-4, atol=1e-4)  # float32 rounding only


def test_sigmoid_quality_head_squashes_only_the_quality_output():
    torch.manual_seed(6)
    linear = build_network("resunet").eval()
    squashed = build_network("resunet", "sigmoid").eval()
    squashed.load_state_dict(linear.state_dict())  # the activation has no parameters
    x = torch.randn(2, 1, 75, 75)
    with torch.inference_mode():
        a, b = linear(x), squashed(x)
        torch.testing.assert_close(b[:, 0], torch.sigmoid(a[:, 0]))
        torch.testing.assert_close(b[:, 1:], a[:, 1:])
        torch.testing.assert_close(inference_network(squashed)(x.contiguous(memory_format=torch.channels_last)),
                                   b, rtol=1e-4, atol=1e-4)
        assert inference_network(build_network("ggcnn", "sigmoid"))(torch.randn(1, 1, 120, 120))[:, 0].max() < 1
    with pytest.raises(ValueError, match=r"quality_activation must be one of \['none', 'sigmoid'\], got 'relu'"):
        build_network("resunet", "relu")


# --- weights ------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["ggcnn", "ggcnn2", "resunet"])
def test_weight_round_trip(tmp_path, name):
    torch.manual_seed(4)
    net = build_network(name).eval()
    card = WeightCard(network=name, data={"recipe": "unit-test"}, metrics={"val_iou_accuracy": 0.5})
    path = save_weights(net, tmp_path / f"{name}.pt", card)
    assert path.with_suffix(".json").is_file()
    loaded, loaded_card = load_weights(path)
    assert loaded_card == card
    x = torch.randn(1, 1, 120, 120)
    with torch.no_grad():
        torch.testing.assert_close(loaded(x), net(x), rtol=0, atol=0)


def test_weight_round_trip_keeps_the_quality_activation(tmp_path):
    net = build_network("ggcnn2", "sigmoid").eval()
    path = save_weights(net, tmp_path / "s.pt", WeightCard(network="ggcnn2", quality_activation="sigmoid"))
    loaded, card = load_weights(path)
    assert card.quality_activation == "sigmoid" and loaded.quality_activation == "sigmoid"
    x = torch.randn(1, 1, 64, 64)
    with torch.no_grad():
        torch.testing.assert_close(loaded(x), net(x), rtol=0, atol=0)
    with pytest.raises(ValueError, match="card.quality_activation='none' but the network's is 'sigmoid'"):
        save_weights(net, tmp_path / "t.pt", WeightCard(network="ggcnn2"))
    with pytest.raises(ValueError, match="WeightCard.quality_activation must be one of"):
        WeightCard(quality_activation="tanh")


def test_weights_need_their_card(tmp_path, net):
    path = save_weights(net, tmp_path / "w.pt", WeightCard())
    path.with_suffix(".json").unlink()
    with pytest.raises(FileNotFoundError, match="no card"):
        load_weights(path)
    with pytest.raises(ValueError, match="card.network='ggcnn2'"):
        save_weights(net, tmp_path / "x.pt", WeightCard(network="ggcnn2"))


def test_default_weights_missing_says_how_to_train(monkeypatch, tmp_path):
    import mvp_tasks.perception.ggcnn as ggcnn_module

    monkeypatch.setattr(ggcnn_module, "default_weights_path", lambda network: tmp_path / "no.pt")
    with pytest.raises(FileNotFoundError, match="scripts/train_ggcnn.py"):
        GGCNNPredictor()
