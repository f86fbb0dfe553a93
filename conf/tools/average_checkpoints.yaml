# @package _global_
# python scripts/average_checkpoints.py run_dir=data/train_v11 epochs=150-220 output=PATH.pt
run_dir: ???          # a scripts/train_ggcnn.py run_dir
epochs: ???           # FIRST-LAST, inclusive: the epoch checkpoints to average
output: ???           # the averaged checkpoint (.pt; its .json card beside it)
data_dir: null        # the run's shards; null: the data_dir its cards record
bn_batches: 200       # training batches that re-estimate batch norm (0: average the statistics)
seed: 0               # seed of the batch-norm batches
threads: 2
