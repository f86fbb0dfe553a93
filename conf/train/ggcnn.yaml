# scripts/train_ggcnn.py: GG-CNN on a folder of grasp shards (scripts/make_grasp_dataset.py).
# Schema: mvp_tasks.perception.train.training.TrainConfig. Default cost: 20 epochs x 100 batches
# x 8 images = 16k training images, about 40 s per epoch for resunet (50 s for ggcnn2) on 2 CPU cores.
#   python scripts/train_ggcnn.py data_dir=data/grasps output=mvp_tasks/perception/weights/resunet_clutter.pt
data_dir: ???                 # folder of *.npz shards; validation holds out whole shards (scenes)
output: ${hydra:runtime.output_dir}/ggcnn_best.pt   # best checkpoint (+ .json card beside it)
run_dir: ${hydra:runtime.output_dir}                # per-epoch checkpoints, metrics.jsonl
network: resunet              # resunet (ours, the shipped default) | ggcnn2 | ggcnn
seed: 0
epochs: 20
batch_size: 8
batches_per_epoch: 100        # null: one pass over the training images per epoch
lr: 0.001                     # Adam
lr_schedule: constant         # constant (the authors') | cosine: per step down to 1 % of lr over all epochs
positive_weight: 10.0         # weight of pixels inside labelled grasps (1: plain GG-CNN MSE); ~3 % of pixels are positive
val_fraction: 0.2             # fraction of shards held out
max_val_images: 200           # seeded subset scored per epoch; null: all
augment: true                 # random exact 90-degree rotations and flips
num_threads: 2
init: data                    # data: rescale hidden layers to unit spread on a training batch (LSUV); glorot: Keras default
time_limit_min: null          # stop after the first epoch ending past this (minutes); null: run all epochs
quality_activation: none      # none: GG-CNN's linear quality head (MSE) | sigmoid: a probability (log-loss)
precision: fp32               # fp32 | bf16: bfloat16 autocast forward (about 2x faster on CPUs with AMX; validation stays fp32)
init_from: null               # a .pt checkpoint of the same network to go on training from (same data_dir, seed, val_fraction)
select_by: iou_accuracy       # the epoch kept: iou_accuracy (validation hits, ties by loss) | loss (validation loss)

hydra:
  run:
    dir: outputs/train_ggcnn/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
