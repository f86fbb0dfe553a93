"""The networks' building blocks: Keras/TensorFlow "same" convolutions and transposed convolutions
(asymmetric padding; exactly ``input * stride`` outputs), the sub-pixel form of a transposed
convolution, and the convolution / residual blocks of ResUNet."""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn


def same_padding(size: int, kernel: int, stride: int, dilation: int = 1) -> tuple[int, int]:
    """(before, after) padding of a TensorFlow/Keras "same" convolution along one axis.

    Output size is ceil(size / stride); the odd pixel of padding goes after (bottom/right).
    """
    out = -(-size // stride)
    effective = (kernel - 1) * dilation + 1
    total = max((out - 1) * stride + effective - size, 0)
    return total // 2, total - total // 2


class SameConv2d(nn.Conv2d):
    """``nn.Conv2d`` with Keras "same" padding, computed from the input size at run time."""

    def __init__(self, in_channels: int, out_channels: int, kernel_size: int, stride: int = 1,
                 dilation: int = 1, bias: bool = True) -> None:
        super().__init__(in_channels, out_channels, kernel_size, stride=stride, padding=0,
                         dilation=dilation, bias=bias)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        (k, _), (s, _), (d, _) = self.kernel_size, self.stride, self.dilation
        top, bottom = same_padding(x.shape[-2], k, s, d)
        left, right = same_padding(x.shape[-1], k, s, d)
        if top == bottom and left == right:
            return F.conv2d(x, self.weight, self.bias, s, (top, left), d)
        if s == 1 and bottom - top == right - left:
            # Pad symmetrically by the larger amount, drop the surplus leading outputs: a
            # view instead of a padded copy of the input.
            extra = bottom - top
            y = F.conv2d(x, self.weight, self.bias, s, (bottom, right), d)
            return y[..., extra:, extra:]
        return F.conv2d(F.pad(x, (left, right, top, bottom)), self.weight, self.bias, s, 0, d)


class SameConvTranspose2d(nn.ConvTranspose2d):
    """``nn.ConvTranspose2d`` with Keras "same" semantics: output = input * stride.

    Keras computes it as the gradient of a "same" convolution, i.e. the full transposed
    convolution ((n - 1) * s + k pixels) cropped by the forward padding (before, after) of
    that convolution; PyTorch crops symmetrically, so we crop ``before`` through
    ``padding`` and the remaining ``after - before`` pixels by slicing.
    """

    def __init__(self, in_channels: int, out_channels: int, kernel_size: int, stride: int,
                 bias: bool = True) -> None:
        super().__init__(in_channels, out_channels, kernel_size, stride=stride, padding=0,
                         bias=bias)

    def crops(self) -> tuple[int, int]:
        """(before, after) crop of the full transposed convolution, per axis; ``after`` is
        negative when kernel < stride (Keras then appends stride - kernel bias-only pixels)."""
        k, s = self.kernel_size[0], self.stride[0]
        total = k - s
        before = max(total, 0) // 2
        return before, total - before

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        before, after = self.crops()
        y = F.conv_transpose2d(x, self.weight, self.bias, self.stride, before,
                               output_padding=max(-after, 0))
        extra = after - before
        return y[..., : y.shape[-2] - extra, : y.shape[-1] - extra] if extra > 0 else y


class SubPixelConvTranspose2d(nn.Module):
    """A :class:`SameConvTranspose2d` rewritten as a dense convolution + pixel shuffle.

    Output pixel y = q * s + r of a stride-s transposed convolution only sees kernel taps
    k = (r + before) mod s + j * s at input positions q + (r + before) // s - j, so each of
    the s^2 output phases is an ordinary small convolution of the input; stacking the
    phases as channels and interleaving them with ``pixel_shuffle`` gives identical numbers
    (Shi et al., "Real-Time Single Image and Video Super-Resolution Using an Efficient
    Sub-Pixel Convolutional Neural Network", CVPR 2016) and is much faster on the CPU.
    Inference only: it is built from a trained layer by :meth:`from_transposed`.
    """

    def __init__(self, weight: torch.Tensor, bias: torch.Tensor, stride: int,
                 padding: tuple[int, int]) -> None:
        super().__init__()
        self.register_buffer("weight", weight)
        self.register_buffer("bias", bias)
        self.stride = stride
        self.pad_before, self.pad_after = padding

    @classmethod
    def from_transposed(cls, layer: SameConvTranspose2d) -> SubPixelConvTranspose2d:
        """The equivalent dense-convolution form of a trained transposed convolution."""
        w = layer.weight.detach()  # (in, out, k, k)
        c_in, c_out, k, _ = w.shape
        s = layer.stride[0]
        before, _ = layer.crops()
        # Per phase r: input offset d = (r + before) // s - j uses tap (r + before) % s + j*s.
        taps: dict[int, list[tuple[int, int]]] = {}
        for r in range(s):
            a, c = divmod(r + before, s)
            taps[r] = [(a - j, c + j * s) for j in range(-(-(k - c) // s))]
        offsets = [d for pairs in taps.values() for d, _ in pairs]
        d_min, d_max = min(offsets), max(offsets)
        size = d_max - d_min + 1
        dense = w.new_zeros(c_out, s, s, c_in, size, size)
        for ry in range(s):
            for dy, ky in taps[ry]:
                for rx in range(s):
                    for dx, kx in taps[rx]:
                        dense[:, ry, rx, :, dy - d_min, dx - d_min] = w[:, :, ky, kx].T
        bias = (layer.bias.detach() if layer.bias is not None else w.new_zeros(c_out))
        return cls(dense.reshape(c_out * s * s, c_in, size, size).contiguous(),
                   bias.repeat_interleave(s * s).contiguous(), s, (-d_min, d_max))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if self.pad_before == self.pad_after:
            y = F.conv2d(x, self.weight, self.bias, 1, self.pad_before)
        else:
            p0, p1 = self.pad_before, self.pad_after
            y = F.conv2d(F.pad(x, (p0, p1, p0, p1)), self.weight, self.bias)
        return F.pixel_shuffle(y, self.stride)


class ConvBNReLU(nn.Sequential):
    """Convolution (no bias, PyTorch's symmetric padding), batch norm, ReLU."""

    def __init__(self, in_channels: int, out_channels: int, kernel_size: int = 3, stride: int = 1,
                 dilation: int = 1, relu: bool = True) -> None:
        layers = [nn.Conv2d(in_channels, out_channels, kernel_size, stride,
                            padding=dilation * (kernel_size - 1) // 2, dilation=dilation, bias=False),
                  nn.BatchNorm2d(out_channels)]
        super().__init__(*layers, *([nn.ReLU(inplace=True)] if relu else []))


class ResidualBlock(nn.Module):
    """Two 3 x 3 ConvBN layers with an identity shortcut (He et al., CVPR 2016), dilated."""

    def __init__(self, channels: int, dilation: int) -> None:
        super().__init__()
        self.body = nn.Sequential(ConvBNReLU(channels, channels, dilation=dilation),
                                  ConvBNReLU(channels, channels, dilation=dilation, relu=False))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return F.relu(x + self.body(x))
