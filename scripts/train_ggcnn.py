"""Train GG-CNN on grasp shards (Hydra app; config conf/train/ggcnn.yaml).

    python scripts/train_ggcnn.py data_dir=data/grasps \
        output=mvp_tasks/perception/weights/ggcnn_clutter.pt

Logs per-epoch losses and validation IoU-accuracy (held-out shards = held-out scenes) to
``<run_dir>/metrics.jsonl``, checkpoints every epoch under ``<run_dir>/checkpoints/`` and
writes the best one, with its card (data recipe, seed, metrics), to ``output``.
"""

from __future__ import annotations

import json
import logging

import hydra
from omegaconf import DictConfig, OmegaConf

from mvp_tasks.perception.train.training import TrainConfig, train

log = logging.getLogger("train_ggcnn")


@hydra.main(version_base=None, config_path="../conf/train", config_name="ggcnn")
def main(cfg: DictConfig) -> None:
    config = TrainConfig(**OmegaConf.to_container(cfg, resolve=True))
    summary = train(config)
    log.info("best checkpoint: %s", json.dumps(summary))


if __name__ == "__main__":
    main()
