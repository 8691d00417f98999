# Not a Hydra option (hence .yml, which Hydra does not read): a config file for `accelerate launch --config_file`.
# accelerate config: DeepSpeed ZeRO-3 (parameters, gradients and optimizer state sharded over the GPUs),
# for full fine-tuning (train.method=full) of models that do not fit on one GPU with data parallelism.
#   accelerate launch --config_file conf/accelerate/deepspeed_zero3.yml -m pipeline stage=sft run=NAME \
#     train=qwen3_8b train.method=full model.path=DIR
# Needs `pip install deepspeed`. LoRA works under ZeRO-3 as well (TRL keeps the adapter in the base dtype).
# zero3_save_16bit_model: the final model is gathered into one 16-bit copy when it is saved.
compute_environment: LOCAL_MACHINE
distributed_type: DEEPSPEED
deepspeed_config:
  deepspeed_multinode_launcher: standard
  offload_optimizer_device: none   # cpu: optimizer state in host memory (slower, fits larger models)
  offload_param_device: none
  zero3_init_flag: true
  zero3_save_16bit_model: true
  zero_stage: 3
num_machines: 1
machine_rank: 0
num_processes: 8        # one per GPU
main_training_function: main
mixed_precision: bf16   # DeepSpeed needs it here too; keep train.precision=auto (bf16) or bf16
rdzv_backend: static
same_network: true
use_cpu: false
