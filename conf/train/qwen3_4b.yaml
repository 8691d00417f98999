# qwen3_4b: the paper's settings (B.3.2) for Qwen3-4B: lr 1e-5, 5 epochs, per-device batch 2,
# gradient accumulation 2, Adam. Pass model.path=<local folder of Qwen/Qwen3-4B> (a hub id where online).
# Applies to every training stage (pipeline/train/methods.py: sft, dpo, cpo); each method's own settings are
# its block train.<method>. The other presets inherit from this one (defaults:) and hold only what differs.
method: lora            # lora | full | qlora (qlora: bitsandbytes and a CUDA GPU only)
init: sft               # dpo/cpo start from: sft (the sft stage's model) | base (the base_model stage's model)
max_length: 8192        # tokens of a row (prompt + answer); longer rows are dropped and counted, never cut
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
suggested_model: Qwen/Qwen3-4B # the base model the preset was tuned for (only named in error messages)
tiny: null              # no tiny model: model.path is required (the base_model stage checks it)
