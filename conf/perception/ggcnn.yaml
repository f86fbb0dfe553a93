# GG-CNN (Morrison et al., RSS 2018) with the authors' pre/post-processing.
# weights: null loads the shipped mvp_tasks/perception/weights/<network>_clutter.pt;
# a .pt path needs its .json card beside it; a .hdf5 path loads the authors' Keras GG-CNN.
_target_: mvp_tasks.perception.ggcnn.GGCNNPredictor
weights: null
network: null                 # null: the weights' own (shipped default: resunet) | resunet | ggcnn2 | ggcnn (each ships a checkpoint)
crop_size: 300                # centre square of the depth image, pixels
out_size: 300                 # network input, pixels (must match the weights' card)
num_threads: null             # torch CPU threads (process-wide); null leaves torch's default
device: cpu
sigma_quality: 2.0            # post-processing Gaussian filters, output pixels
sigma_angle: 1.0
sigma_width: 1.0
precision: auto               # auto: bf16 where the CPU has AMX or AVX512-BF16, else fp32 | fp32 | bf16 (the forward pass in bfloat16 autocast)
retain_heap: true             # keep freed memory in the heap (process-wide): frames do not page-fault their large buffers again
trace: true                   # run the network traced (TorchScript): the same outputs as eager, without Python's call of each module
