# qwen3_4b: the paper's settings (B.3.2) for its 4B, Qwen3-4B-Instruct-2507: full fine-tuning at lr 1e-5,
# 5 epochs, per-device batch 2, gradient accumulation 2, Adam. Pass model.path=<local folder of
# Qwen/Qwen3-4B-Instruct-2507> (a hub id where online), and model=qwen3_4b_instruct_2507 for its chat and sampling
# settings. LoRA instead: train=qwen3_4b_lora (its own learning rate).
# Applies to every training stage (pipeline/train/methods.py: sft, dpo, cpo); each method's own settings are
# its block train.<method>. The other presets inherit from this one (defaults:) and hold only what differs.
# Memory: full fine-tuning keeps fp32 master weights, gradients and Adam's two moments, ~16 bytes a parameter
# (~64 GB for 4B) before activations: on one 80 GB GPU only short rows fit; for the long ones launch over several
# GPUs with ZeRO-3 (conf/accelerate/deepspeed_zero3.yml), as for the 8B.
method: full            # lora | full | qlora (qlora: bitsandbytes and a CUDA GPU only); the paper fine-tunes fully
init: sft               # dpo/cpo start from: sft (the sft stage's model) | base (the base_model stage's model)
# Tokens of a row (prompt + answer); longer rows are dropped (never cut) and counted per plan-length bin: a warning,
# metrics.json, the dataset card. The paper's rows: template answers pass 8,192 tokens from ~31-step plans (58 steps
# ~ 12.9k) and LLM CoTs run to 65,536 new tokens (B.3.2) after a prompt of a few thousand; 73,728 = 65,536 + 8,192
# keeps them all, within Qwen3-4B-Instruct-2507's native context of 262,144 (config.json max_position_embeddings;
# train.max_length over the model's context is refused). Rows that long need ZeRO-3 over several GPUs.
max_length: 73728
# null: train on every row of the train split. N: on N rows of it, the first N of one permutation seeded by
# train.seed: the same rows every run, and a larger N holds a smaller one's (benchmarks/learning_curve.py). More
# rows than the split has is an error. Every training stage (sft, dpo, cpo, grpo) cuts its own dataset's train
# split so; the eval split stays whole.
rows: null
epochs: 5
max_steps: -1           # > 0: stop after this many optimizer steps (overrides epochs)
learning_rate: 1.0e-5
per_device_batch_size: 2
gradient_accumulation_steps: 2
optimizer: adamw_torch  # torch AdamW; with weight_decay 0 it is plain Adam (the paper's optimizer)
weight_decay: 0.0
lr_scheduler: linear
warmup: 0             # linear warmup: a number of optimizer steps, or a fraction < 1 of all steps
max_grad_norm: 1.0
seed: 0
precision: auto         # auto: bf16 on a CUDA GPU that has it (else fp16), fp32 on CPU | bf16 | fp16 | fp32
activation_checkpointing: true   # recompute activations in the backward pass: saves GPU memory, costs ~20% time
report_to: none         # trainer logs besides metrics.json: none | tensorboard | wandb | ... | a list of them
                        # (TensorBoard: under <stage>/checkpoints/<key>/runs/)
logging_steps: 10       # optimizer steps between loss logs (the curve in loss.png has this resolution)
save_steps: 200         # optimizer steps between checkpoints (resume starts from the last one)
save_total_limit: 2     # checkpoints kept (null: all)
eval: true              # compute the eval split's loss once at the end (skipped when that split is empty)
lora:                   # for method lora and qlora
  r: 16
  alpha: 32
  dropout: 0.05
  target_modules: all-linear  # every linear layer but the output head; or a list of module names
qlora:                  # method qlora: the frozen base in 4 bits (bitsandbytes, CUDA only)
  quant_type: nf4
  double_quant: true
dpo:                    # stage dpo: TRL DPOTrainer
  beta: 0.1             # strength of the pull towards the reference (starting) model
  loss_type: sigmoid    # DPO's own loss; TRL lists the others (ipo, hinge, ...)
cpo:                    # stage cpo: TRL's Contrastive Preference Optimization (trl.experimental.cpo),
                        # not the paper's "Constrained Policy Optimization"
  beta: 0.1
  loss_type: sigmoid    # sigmoid (CPO) | hinge | ipo | simpo | alphapo
  cpo_alpha: 1.0        # weight of the behaviour-cloning (NLL) term on the chosen answer
  simpo_gamma: 0.5      # target reward margin, only for loss_type=simpo
grpo:                   # stage grpo: TRL GRPOTrainer, the validator as reward (pipeline/train/grpo.py)
  num_generations: 8    # answers sampled per prompt (GRPO's group; the advantage is relative within it)
  max_completion_length: 4096  # tokens an answer may take; one that reaches it was cut (cost.over_budget)
  temperature: 0.7      # sampling temperature of the answers (Qwen3-4B-Instruct-2507's card)
  beta: 0.04            # KL weight towards the starting model (0: no reference model is kept)
  learning_rate: null   # grpo's own step size (null: train.learning_rate)
  per_device_batch_size: null  # grpo's own answers per device per step (null: train.per_device_batch_size)
  max_steps: null       # grpo's own length in optimizer steps (null: train.epochs); a train.max_steps >= 1 wins
  extract: lenient      # how <FINAL> is read: lenient (an unterminated block counts) | strict (the paper's)
  use_vllm: false       # sample the answers with vLLM (TRL's GRPOConfig.use_vllm; needs the vllm extra and a GPU)
  vllm_mode: colocate   # colocate: vLLM in the training process | server: a `trl vllm-serve` beside it
  reward:               # reward = success * success + progress * progress_score (eq. 9, eq. 10) - cost term
    success: 1.0
    progress: 1.0
  cost:                 # cost of an answer: the sum of the kinds it is (the cost term is cost.weight * cost)
    invalid: 1.0        # a step whose preconditions fail (the validator's first_invalid_step)
    unparsable: 1.0     # no <FINAL> block, or none of its lines is a step
    over_budget: 0.5    # the answer ran into max_completion_length
    weight: 0.5         # the cost's weight; with the Lagrangian, its starting value
  lagrangian:           # constrained policy optimization (the paper's CPO read as RL): E[cost] <= d
    enabled: false      # true: the cost weight follows dual ascent, max(0, w + lr * (mean cost - d)) per batch
    d: 0.1              # the constraint's bound on the expected cost
    lr: 0.05            # dual ascent step
accelerate_config: null # the `accelerate launch --config_file` this preset expects (null: a plain process);
                        # a stage started without it logs the command to use
suggested_model: Qwen/Qwen3-4B-Instruct-2507 # the base model the preset was tuned for (only named in error messages)
tiny: null              # no tiny model: model.path is required (the base_model stage checks it)
