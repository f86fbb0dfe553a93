"""Fixtures shared by the perception tests."""

import pytest
import torch

from mvp_tasks.perception.networks import GGCNN


@pytest.fixture(scope="module")
def net() -> GGCNN:
    torch.manual_seed(0)
    net = GGCNN().eval()
    with torch.no_grad():  # non-zero biases, so bias handling is tested too
        for m in net.modules():
            if hasattr(m, "bias") and m.bias is not None:
                m.bias.uniform_(-0.1, 0.1)
    return net
