# @package _global_
# python scripts/eval_ggcnn.py data_dir=data/grasps_v1 [weights=PATH] [images=test] [breakdown=true]
data_dir: ???          # folder of grasp shards (*.npz)
weights: null          # a .pt checkpoint with its .json card, or a Keras .hdf5; null: the shipped default
images: test           # test | val | held_out | all (see the script's docstring)
batch_size: 8
threads: 2
precision: fp32        # arithmetic of the forward passes: fp32 | bf16
breakdown: false       # also why the top grasps miss, the top-5 accuracy and the accuracy per camera height
oracle: false          # score the target maps instead of the network: the labels' own ceiling
write_card: false      # record the test figures in the checkpoint's card (.pt only)
