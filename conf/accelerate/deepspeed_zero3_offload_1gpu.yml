# Not a Hydra option (hence .yml): a config file for `accelerate launch --config_file`.
# One 80 GB GPU, the paper's full fine-tuning of the 4B (experiment=paper_1gpu): DeepSpeed ZeRO-3 with the
# optimizer state and the parameters offloaded to host memory. Full fine-tuning keeps ~16 bytes a parameter
# (bf16 weights and gradients, fp32 master weights and Adam's two moments: ~64 GB for 4B), which with the
# activations of 73,728-token rows does not fit the GPU; offloaded, the fp32 state (~48 GB) lives in host
# memory (the machine needs ~80 GB of RAM free) and the GPU holds the working weights, gradients and the
# checkpointed activations. Slower than several GPUs (each step moves the state over PCIe); not run here.
#   accelerate launch --config_file conf/accelerate/deepspeed_zero3_offload_1gpu.yml -m pipeline stage=sft \
#     experiment=paper_1gpu model.path=/models/Qwen3-4B-Instruct-2507
# Needs `pip install deepspeed`. The multi-GPU preset beside it: deepspeed_zero3.yml (8 processes).
compute_environment: LOCAL_MACHINE
distributed_type: DEEPSPEED
deepspeed_config:
  offload_optimizer_device: cpu
  offload_param_device: cpu
  zero3_init_flag: true
  zero3_save_16bit_model: true
  zero_stage: 3
num_machines: 1
machine_rank: 0
num_processes: 1        # one GPU: the effective batch is per_device_batch_size x gradient_accumulation_steps
main_training_function: main
mixed_precision: bf16
rdzv_backend: static
same_network: true
use_cpu: false
