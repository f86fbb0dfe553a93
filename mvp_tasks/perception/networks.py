"""GG-CNN and GG-CNN2 in PyTorch, with Keras/TensorFlow "same" padding semantics.

GG-CNN: Morrison, Corke, Leitner, "Closing the Loop for Robotic Grasping: A Real-time,
Generative Grasp Synthesis Approach", RSS 2018, Fig. 3: three convolutions (9/5/3 kernels,
strides 3/2/2, 32/16/8 filters), three transposed convolutions mirroring them, and four
2 x 2 linear heads: grasp quality Q, cos 2phi, sin 2phi and width W.

GG-CNN2: Morrison, Corke, Leitner, "Learning robust, real-time, reactive robotic grasping",
IJRR 2019: two stride-1 stages with max-pooling, two dilated convolutions, and bilinear
up-sampling back to the input size, with 1 x 1 heads.

ResUNet (ours, :class:`ResUNet`): a small residual U-Net with a receptive field wider than
the crop, for bins where a grasp is free or not depending on neighbours far from it.

Every network maps (N, 1, H, W) normalised depth to (N, 4, H, W) raw outputs in the channel
order of :data:`OUTPUT_CHANNELS`; no filtering and no width rescaling happens here. The
quality output is linear (GG-CNN's) or, with ``build_network(name, "sigmoid")``, a
probability (:data:`QUALITY_ACTIVATIONS`; the shipped ResUNet's).

The authors released GG-CNN trained in Keras, whose "same" padding is asymmetric (the extra
row/column goes to the bottom/right) and whose "same" transposed convolutions produce
exactly ``input * stride`` pixels. :class:`~.layers.SameConv2d` and
:class:`~.layers.SameConvTranspose2d` reproduce both, so one GG-CNN class serves our checkpoints
and the authors' weights.
:func:`inference_network` rewrites a trained network into an exactly equivalent, faster
form for the CPU (sub-pixel convolutions instead of transposed convolutions).
"""

from __future__ import annotations

import copy

import torch
import torch.nn.functional as F
from torch import nn
from torch.nn.utils.fusion import fuse_conv_bn_eval

from mvp_tasks.perception.layers import (
    ConvBNReLU,
    ResidualBlock,
    SameConv2d,
    SameConvTranspose2d,
    SubPixelConvTranspose2d,
)
from mvp_tasks.validation import check_choice

#: Channel order of every network's output.
OUTPUT_CHANNELS = ("quality", "cos2phi", "sin2phi", "width")
#: What the quality output passes through: nothing (GG-CNN's linear head, trained by MSE),
#: or a sigmoid, so quality is a probability in (0, 1) (trained by log-loss, see training.py).
QUALITY_ACTIVATIONS = ("none", "sigmoid")


class GGCNN(nn.Module):
    """The GG-CNN of Morrison et al. (RSS 2018), Keras-compatible layer semantics.

    Layer names follow the paper's figure; ``heads`` stacks the four 2 x 2 output
    convolutions (Keras: pos_out, cos_out, sin_out, width_out) into one 4-channel layer.
    """

    #: Input height and width must be multiples of this (the product of the strides).
    size_multiple = 12
    name = "ggcnn"
    quality_activation = "none"  # see QUALITY_ACTIVATIONS and build_network

    def __init__(self, filters: tuple[int, ...] = (32, 16, 8, 8, 16, 32),
                 kernels: tuple[int, ...] = (9, 5, 3, 3, 5, 9),
                 strides: tuple[int, ...] = (3, 2, 2, 2, 2, 3)) -> None:
        super().__init__()
        if not (len(filters) == len(kernels) == len(strides) == 6):
            raise ValueError(f"GGCNN: filters, kernels and strides need 6 entries each, got "
                             f"{filters!r}, {kernels!r}, {strides!r}")
        f, k, s = filters, kernels, strides
        self.conv1 = SameConv2d(1, f[0], k[0], s[0])
        self.conv2 = SameConv2d(f[0], f[1], k[1], s[1])
        self.conv3 = SameConv2d(f[1], f[2], k[2], s[2])
        self.convt1 = SameConvTranspose2d(f[2], f[3], k[3], s[3])
        self.convt2 = SameConvTranspose2d(f[3], f[4], k[4], s[4])
        self.convt3 = SameConvTranspose2d(f[4], f[5], k[5], s[5])
        self.heads = SameConv2d(f[5], len(OUTPUT_CHANNELS), 2)
        self.size_multiple = s[0] * s[1] * s[2]
        for m in self.modules():
            if isinstance(m, (nn.Conv2d, nn.ConvTranspose2d)):
                nn.init.xavier_uniform_(m.weight)  # Keras' default (glorot_uniform)
                nn.init.zeros_(m.bias)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        _check_input(self, x)
        x = F.relu(self.conv1(x))
        x = F.relu(self.conv2(x))
        x = F.relu(self.conv3(x))
        x = F.relu(self.convt1(x))
        x = F.relu(self.convt2(x))
        x = F.relu(self.convt3(x))
        return activate_quality(self, self.heads(x))


class GGCNN2(nn.Module):
    """GG-CNN2 (Morrison et al., IJRR 2019): dilated convolutions, bilinear up-sampling."""

    size_multiple = 4
    name = "ggcnn2"
    quality_activation = "none"  # see QUALITY_ACTIVATIONS and build_network

    def __init__(self, filters: tuple[int, int, int, int] = (16, 16, 32, 16)) -> None:
        super().__init__()
        f1, f2, f3, f4 = filters
        self.features = nn.Sequential(
            SameConv2d(1, f1, 11), nn.ReLU(inplace=True),
            SameConv2d(f1, f1, 5), nn.ReLU(inplace=True),
            nn.MaxPool2d(2, 2),
            SameConv2d(f1, f2, 5), nn.ReLU(inplace=True),
            SameConv2d(f2, f2, 5), nn.ReLU(inplace=True),
            nn.MaxPool2d(2, 2),
            SameConv2d(f2, f3, 5, dilation=2), nn.ReLU(inplace=True),
            SameConv2d(f3, f3, 5, dilation=4), nn.ReLU(inplace=True),
            nn.Upsample(scale_factor=2, mode="bilinear", align_corners=False),
            SameConv2d(f3, f4, 3), nn.ReLU(inplace=True),
            nn.Upsample(scale_factor=2, mode="bilinear", align_corners=False),
            SameConv2d(f4, f4, 3), nn.ReLU(inplace=True),
        )
        self.heads = nn.Conv2d(f4, len(OUTPUT_CHANNELS), 1)
        for m in self.modules():
            if isinstance(m, nn.Conv2d):
                nn.init.xavier_uniform_(m.weight)
                nn.init.zeros_(m.bias)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        _check_input(self, x)
        return activate_quality(self, self.heads(self.features(x)))


class ResUNet(nn.Module):
    """Our generative grasp network: a small residual U-Net that predicts at half resolution.

    Same interface and outputs as GG-CNN (four maps per pixel), built for bins rather than
    Cornell's single objects. Whether a grasp is free depends on neighbours up to a finger
    length beyond an 8 cm opening (~200 px from 0.2 m), more than GG-CNN2 sees (~136 px),
    and GG-CNN2 spends most of its 1.6 GMACs on 16-channel convolutions at full resolution.
    Here an encoder at strides 2 / 4 / 8 ends in dilated residual blocks (dilations 1, 2,
    4, 8: a receptive field wider than the 300 px input), a decoder adds the skips back
    (U-Net, Ronneberger et al., MICCAI 2015; residual blocks as GR-ConvNet, Kumra et al.,
    IROS 2020), the heads run at stride 2 and their outputs are bilinearly up-sampled to
    the input size. Batch norm trains it; :func:`inference_network` folds it into the
    convolutions.
    """

    size_multiple = 1
    name = "resunet"
    quality_activation = "none"  # see QUALITY_ACTIVATIONS and build_network

    def __init__(self, channels: tuple[int, int, int] = (16, 32, 96),
                 dilations: tuple[int, ...] = (1, 2, 4, 8)) -> None:
        super().__init__()
        c1, c2, c3 = channels
        self.enc1 = nn.Sequential(ConvBNReLU(1, c1, 5, stride=2), ConvBNReLU(c1, c1))
        self.enc2 = nn.Sequential(ConvBNReLU(c1, c2, stride=2), ConvBNReLU(c2, c2))
        self.enc3 = nn.Sequential(ConvBNReLU(c2, c3, stride=2),
                                  *(ResidualBlock(c3, d) for d in dilations))
        self.lateral3, self.dec2 = nn.Conv2d(c3, c2, 1), ConvBNReLU(c2, c2)
        self.lateral2, self.dec1 = nn.Conv2d(c2, c1, 1), ConvBNReLU(c1, c1)
        self.heads = nn.Conv2d(c1, len(OUTPUT_CHANNELS), 1)
        for m in self.modules():
            if isinstance(m, nn.Conv2d):
                nn.init.kaiming_uniform_(m.weight, nonlinearity="relu")
                if m.bias is not None:
                    nn.init.zeros_(m.bias)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        _check_input(self, x)
        skip1 = self.enc1(x)
        skip2 = self.enc2(skip1)
        y = self.enc3(skip2)
        y = self.dec2(skip2 + _upsample(self.lateral3(y), skip2))
        y = self.dec1(skip1 + _upsample(self.lateral2(y), skip1))
        # NCHW before up-sampling: faster than channels-last here, and what callers want
        return activate_quality(self, _upsample(self.heads(y).contiguous(), x))


def _upsample(x: torch.Tensor, like: torch.Tensor) -> torch.Tensor:
    """Bilinear up-sampling of ``x`` to the height and width of ``like``."""
    return F.interpolate(x, size=like.shape[-2:], mode="bilinear", align_corners=False)


#: The networks by the name used in configs and weight cards.
NETWORKS: dict[str, type[nn.Module]] = {"ggcnn": GGCNN, "ggcnn2": GGCNN2, "resunet": ResUNet}


def build_network(name: str, quality_activation: str = "none") -> nn.Module:
    """A freshly initialised network by name (see :data:`NETWORKS`) whose quality output
    goes through ``quality_activation`` (see :data:`QUALITY_ACTIVATIONS`)."""
    if name not in NETWORKS:
        raise ValueError(f"network must be one of {sorted(NETWORKS)}, got {name!r}")
    check_quality_activation(quality_activation)
    net = NETWORKS[name]()
    net.quality_activation = quality_activation
    return net


def check_quality_activation(value: str, field: str = "quality_activation") -> None:
    """ValueError naming ``field`` unless ``value`` is one of :data:`QUALITY_ACTIVATIONS`."""
    check_choice(field, value, QUALITY_ACTIVATIONS)


def activate_quality(net: nn.Module, out: torch.Tensor) -> torch.Tensor:
    """``out`` (N, 4, H, W) with its quality channel through ``net.quality_activation``."""
    if net.quality_activation == "none":
        return out
    if not torch.is_grad_enabled():  # inference: in place, no copy of the other three maps
        out[:, :1].sigmoid_()
        return out
    return torch.cat((torch.sigmoid(out[:, :1]), out[:, 1:]), dim=1)


def _check_input(net: nn.Module, x: torch.Tensor) -> None:
    shape = tuple(int(v) for v in x.shape)  # ints, also while tracing
    if len(shape) != 4 or shape[1] != 1:
        raise ValueError(f"{type(net).__name__}: input must be (N, 1, H, W), got {shape}")
    m = net.size_multiple
    if shape[-2] % m or shape[-1] % m:
        raise ValueError(f"{type(net).__name__}: input height and width must be multiples of "
                         f"{m}, got {shape[-2:]}")


class _FastGGCNN(nn.Module):
    """Inference-only GG-CNN: transposed convolutions as sub-pixel convolutions."""

    size_multiple = GGCNN.size_multiple

    def __init__(self, net: GGCNN) -> None:
        super().__init__()
        self.size_multiple = net.size_multiple
        self.conv1, self.conv2, self.conv3 = (copy.deepcopy(net.conv1), copy.deepcopy(net.conv2),
                                              copy.deepcopy(net.conv3))
        self.convt1 = SubPixelConvTranspose2d.from_transposed(net.convt1)
        self.convt2 = SubPixelConvTranspose2d.from_transposed(net.convt2)
        self.convt3 = SubPixelConvTranspose2d.from_transposed(net.convt3)
        self.heads = copy.deepcopy(net.heads)
        self.quality_activation = net.quality_activation

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        _check_input(self, x)
        x = F.relu_(self.conv1(x.contiguous(memory_format=torch.channels_last)))
        x = F.relu_(self.conv2(x))
        x = F.relu_(self.conv3(x))
        x = F.relu_(self.convt1(x))
        x = F.relu_(self.convt2(x))
        x = F.relu_(self.convt3(x))
        return activate_quality(self, self.heads(x))


def inference_network(net: nn.Module) -> nn.Module:
    """An exactly equivalent copy of ``net`` for fast CPU inference (eval mode, no grads).

    GG-CNN's transposed convolutions become sub-pixel convolutions; batch norms (eval mode)
    are folded into the convolutions before them; every network's
    weights go channels-last (NHWC), which oneDNN runs much faster on the CPU than
    NCHW; feed it channels-last input too. The result shares no parameters with ``net``.
    """
    fast = _FastGGCNN(net) if isinstance(net, GGCNN) else copy.deepcopy(net).eval()
    _fold_batch_norms(fast)
    fast = fast.to(memory_format=torch.channels_last).eval()
    for p in fast.parameters():
        p.requires_grad_(False)
    return fast


def _fold_batch_norms(module: nn.Module) -> None:
    """Fold each ``Conv2d, BatchNorm2d`` pair of a Sequential in ``module`` (eval mode) into
    one convolution, in place; the norm is dropped."""
    for child in module.children():
        if isinstance(child, nn.Sequential):
            for i in reversed(range(len(child) - 1)):
                conv, norm = child[i], child[i + 1]
                if isinstance(conv, nn.Conv2d) and isinstance(norm, nn.BatchNorm2d):
                    child[i] = fuse_conv_bn_eval(conv, norm)
                    del child[i + 1]
        _fold_batch_norms(child)
