# @package _global_
# experiment=paper on one 80 GB GPU: the same data, full fine-tuning and rows (train.max_length 73,728), trained
# under DeepSpeed ZeRO-3 with CPU offload (conf/accelerate/deepspeed_zero3_offload_1gpu.yml; launch the sft stage
# with it, docs/training.md "One GPU"). The effective batch is pinned to the paper's per-device batch x
# accumulation on one process: 2 x 2 x 1 = 4 rows an optimizer step (ours: the paper's 2 x 2 is per device on
# an unstated number of GPUs). The multi-GPU run is experiment=paper itself (deepspeed_zero3.yml: 2 x 2 x 8 = 32).
defaults:
  - paper
  - _self_

run: paper_1gpu
train:
  per_device_batch_size: 2       # B.3.2
  gradient_accumulation_steps: 2 # B.3.2; on one process the effective batch is 4
  activation_checkpointing: true # needed for 73,728-token rows on one GPU
  accelerate_config: conf/accelerate/deepspeed_zero3_offload_1gpu.yml  # the launch it expects (one process)
