# Not a Hydra option (hence .yml, which Hydra does not read): a config file for `accelerate launch --config_file`.
# accelerate config: data-parallel training on every GPU of one machine (DDP).
#   accelerate launch --config_file conf/accelerate/multi_gpu.yml -m pipeline stage=sft run=NAME train=qwen3_4b model.path=DIR
# Each process trains on its share of every batch: the effective batch is
# train.per_device_batch_size x train.gradient_accumulation_steps x num_processes.
# Mixed precision comes from train.precision (bf16 on GPUs that have it), not from here.
compute_environment: LOCAL_MACHINE
distributed_type: MULTI_GPU
num_machines: 1
machine_rank: 0
num_processes: 8        # one per GPU; set to the GPUs you have (or pass --num_processes N)
gpu_ids: all
main_training_function: main
mixed_precision: "no"   # the stage's TrainingArguments set bf16/fp16 (train.precision)
rdzv_backend: static
same_network: true
use_cpu: false
