"""GG-CNN weights as data: a ``.pt`` state dict with a ``.json`` card beside it.

The card (torchvision's idea of weights that carry their pre-processing) says which
network the state dict is for, the input size and width scale it was trained with, how
its input was normalised, and where it came from: the data recipe, seed and metrics.
``load_weights`` accepts our ``.pt`` checkpoints and the authors' Keras ``.hdf5``/``.h5``.
Nothing is loaded at import time.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import torch
from torch import nn

from mvp_tasks.perception.networks import NETWORKS, build_network, check_quality_activation
from mvp_tasks.perception.preprocessing import WIDTH_SCALE_PX

CARD_FORMAT = "mvp_tasks.ggcnn-weights/1"
#: Where the shipped checkpoints live: ``<network>_clutter.pt`` and its ``.json`` card.
WEIGHTS_DIR = Path(__file__).resolve().parent / "weights"
#: The network of the default ``perception=ggcnn``: its shipped checkpoint is the better one
#: (see weights/README.md).
DEFAULT_NETWORK = "resunet"
KERAS_SUFFIXES = (".hdf5", ".h5")


@dataclass(frozen=True)
class WeightCard:
    """What a checkpoint is and how to feed it.

    ``input_size``: the square network input (pixels) it was trained on;
    ``width_scale_px``: raw width output x this = width in input pixels;
    ``normalisation``: the input transform (GG-CNN: depth minus its mean, clipped to +-1);
    ``source``: ``"trained"`` (scripts/train_ggcnn.py) or ``"keras"`` (the authors' file);
    ``quality_activation``: what the quality output passes through (``"none"``: GG-CNN's
    linear head; ``"sigmoid"``: a probability), see
    :data:`~mvp_tasks.perception.networks.QUALITY_ACTIVATIONS`;
    ``data``, ``training``, ``metrics``: free-form provenance (recipe, seed, scores).
    """

    network: str = "ggcnn"
    input_size: int = 300
    width_scale_px: float = WIDTH_SCALE_PX
    normalisation: str = "depth minus mean, clipped to [-1, 1]"
    angle_convention: str = "finger axis from +col towards -row (counter-clockwise as displayed)"
    source: str = "trained"
    quality_activation: str = "none"
    data: dict = field(default_factory=dict)
    training: dict = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)
    format: str = CARD_FORMAT

    def __post_init__(self) -> None:
        if self.network not in NETWORKS:
            raise ValueError(f"WeightCard.network must be one of {sorted(NETWORKS)}, "
                             f"got {self.network!r}")
        check_quality_activation(self.quality_activation, "WeightCard.quality_activation")
        if self.input_size <= 0:
            raise ValueError(f"WeightCard.input_size must be > 0, got {self.input_size!r}")

    def to_json(self) -> str:
        return json.dumps(asdict(self), indent=2, sort_keys=True)

    @classmethod
    def from_dict(cls, values: dict) -> WeightCard:
        known = {k: v for k, v in values.items() if k in cls.__dataclass_fields__}
        return cls(**known)


def card_path(weights_path: str | Path) -> Path:
    """The card beside a checkpoint: same name, ``.json`` suffix."""
    return Path(weights_path).with_suffix(".json")


def default_weights_path(network: str = DEFAULT_NETWORK) -> Path:
    """The shipped checkpoint of ``network`` (may not exist yet)."""
    return WEIGHTS_DIR / f"{network}_clutter.pt"


def read_card(weights_path: str | Path) -> WeightCard:
    """The card of a ``.pt`` checkpoint, without loading its weights."""
    return WeightCard.from_dict(json.loads(card_path(weights_path).read_text()))


def save_weights(net: nn.Module, path: str | Path, card: WeightCard) -> Path:
    """Write ``net``'s state dict to ``path`` (.pt) and ``card`` to the .json beside it."""
    path = Path(path)
    if path.suffix != ".pt":
        raise ValueError(f"save_weights: path must end in .pt, got {str(path)!r}")
    if getattr(net, "name", card.network) != card.network:
        raise ValueError(f"save_weights: card.network={card.network!r} but the network is "
                         f"{getattr(net, 'name', type(net).__name__)!r}")
    if getattr(net, "quality_activation", "none") != card.quality_activation:
        raise ValueError(f"save_weights: card.quality_activation={card.quality_activation!r} but "
                         f"the network's is {net.quality_activation!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().cpu() for k, v in net.state_dict().items()}
    torch.save(state, path)
    card_path(path).write_text(card.to_json() + "\n")
    return path


def load_weights(path: str | Path) -> tuple[nn.Module, WeightCard]:
    """A network in eval mode and its card, from a ``.pt`` + ``.json`` or a Keras ``.hdf5``."""
    path = Path(path)
    if path.suffix.lower() in KERAS_SUFFIXES:
        from mvp_tasks.perception.keras_import import load_keras_ggcnn

        net = load_keras_ggcnn(path)
        return net, WeightCard(network="ggcnn", source="keras",
                               data={"dataset": "Cornell grasping dataset", "file": path.name})
    if not path.is_file():
        raise FileNotFoundError(f"GG-CNN weights not found: {path}")
    cpath = card_path(path)
    if not cpath.is_file():
        raise FileNotFoundError(f"GG-CNN weights {path} have no card {cpath}; a checkpoint "
                                f"needs its pre-processing metadata beside it")
    card = read_card(path)
    net = build_network(card.network, card.quality_activation)
    state = torch.load(path, map_location="cpu", weights_only=True)
    net.load_state_dict(state)
    return net.eval(), card
