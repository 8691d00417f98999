# tiny: a random-init small Llama with a tokenizer trained on the run's own data (CPU, minutes).
# Used by the quickstart and the tests; it is a real model trained for real, reported as such.
# Applies to the stages sft, dpo and cpo (TRL's SFTTrainer, DPOTrainer and, for cpo, TRL's
# Contrastive Preference Optimization: not the paper's "Constrained Policy Optimization").
method: full            # lora | full | qlora. full here: a random-init model has nothing to keep, and LoRA over
                        # frozen random weights learns little (20 steps: loss 5.9 -> 5.1 with LoRA, -> 3.8 full)
init: sft               # dpo/cpo start from: sft (the sft stage's model) | base (model.path, or the tiny model)
max_length: 2048        # tokens of a row (prompt + answer); longer rows are dropped and counted, never cut
                        # (at most tiny.max_positions; make_cot's rows run to a few thousand tokens)
epochs: 3
max_steps: -1           # > 0: stop after this many optimizer steps (overrides epochs)
learning_rate: 2.0e-3   # a 2-layer random model needs a far larger step than a pretrained one
per_device_batch_size: 2
gradient_accumulation_steps: 2
optimizer: adamw_torch  # torch AdamW; with weight_decay 0 it is plain Adam (the paper's optimizer)
weight_decay: 0.0
lr_scheduler: linear
warmup: 0             # linear warmup: a number of optimizer steps, or a fraction < 1 of all steps
max_grad_norm: 1.0
seed: 0
precision: auto         # auto: bf16 on a CUDA GPU that has it (else fp16), fp32 on CPU | bf16 | fp16 | fp32
activation_checkpointing: false  # recompute activations in the backward pass: saves GPU memory, costs ~20% time
logging_steps: 1        # optimizer steps between loss logs (the curve in loss.png has this resolution)
save_steps: 50          # optimizer steps between checkpoints (resume starts from the last one)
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
cpo:                    # stage cpo: TRL's Contrastive Preference Optimization (trl.experimental.cpo)
  beta: 0.1
  loss_type: sigmoid    # sigmoid (CPO) | hinge | ipo | simpo | alphapo
  cpo_alpha: 1.0        # weight of the behaviour-cloning (NLL) term on the chosen answer
  simpo_gamma: 0.5      # target reward margin, only for loss_type=simpo
suggested_model: null   # the base model the preset was tuned for (only named in error messages)
tiny:                   # the model built when model.path is null (pipeline.models.tiny)
  vocab_size: 512       # BPE target; the tokenizer learns from the run's make_cot texts
  hidden_size: 64
  layers: 2
  heads: 4
  max_positions: 2048   # the longest sequence the model is built for (>= max_length)
  init_std: 0.02
  seed: 0
