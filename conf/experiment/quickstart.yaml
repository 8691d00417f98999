# @package _global_
# The quickstart: every stage of the spine, offline, on 2 CPU cores in under 10 minutes, showing a model learn
# to plan. `python -m pipeline` with no arguments runs it (stage=all experiment=quickstart run=quickstart).
# A small Llama built from scratch (train=tiny, base_model) is trained with TRL on the run's own data: bw_classic
# problems of 3-5 blocks in the compact format (cot.format=compact: init and goal atoms, the plan as the answer;
# tens of tokens a row instead of the paper's thousands), then evaluated by the validator on held-out problems
# (no held-out problem is a renaming of a training one: sample.holdout=renaming), beside the planner's row and
# three unseen household families (the generalization gap, shown as it is). grpo then goes on from the sft model
# with the validator as the reward (P2E-SFT-GRPO), and evaluate scores both.
run: quickstart
stage: all           # the whole chain when no stage is given (a stage=NAME on the command line wins)
families: [bw_classic, prepare_experiment, reorganize_room, machine_parts_assembly]
stages: [gen_domains, report]  # the targets; stage=all also runs what they need (the rows' sft, grpo, base)

sample:
  counts:
    bw_classic: {train: 4000, eval: 200}   # 6,000 exhaust the exact-distinct 4-6 step problems of 3-5 blocks
    prepare_experiment: {train: 0, eval: 10}
    reorganize_room: {train: 0, eval: 10}
    machine_parts_assembly: {train: 0, eval: 10}
  families:
    bw_classic:          # 3-5 blocks: optimal plans of 2-16 steps (every move is two actions)
      sizes: {min: 3, max: 5}
      generator_args: {}   # uniform draws, as the bins below are shaped to (not family.yaml's near-goal half)
      length:
        max: 16
        bins: [0, 4, 8, 12, 16]
        closed: true
        train_ratio: [0.5, 10, 8, 1.5] # about the lengths random 3-5 block problems have (few are 2 or 14-16 long)
        eval_ratio: [0.5, 10, 8, 1.5] # a random holdout of the same shape
  dedupe: exact        # several namings of one problem may be trained on (more data for the same planner work) ...
  holdout: renaming    # ... but no held-out problem is a renaming of a training one
  batch: 64
  optimal_timeout: 5
  fallback_timeout: 5
solve:
  ff: false            # the labelled optimal plan is the training answer: no planner call per problem
  variants: 0
planner:
  timeout: 10          # per call of evaluate's planner row
cot:
  format: compact
  style: plan
  plans: [optimal]
  paraphrase: none
  preference:
    pairs_per_problem: 0
train:
  epochs: 16           # train loss 0.038, held-out eval loss 0.092 (without weight decay 0.042 and 0.153: it fit the
                       # training classes; fewer epochs: higher both)
  max_length: 256
  learning_rate: 3.0e-3
  weight_decay: 1.0    # AdamW's decoupled decay against fitting the training classes: held-out success 0.535 / 0.66
                       # / 0.705 / 0.72 / 0.605 at 0 / 0.1 / 0.5 / 1.0 / 2.0 (same rows and model, one thread)
  per_device_batch_size: 32
  gradient_accumulation_steps: 1
  warmup: 0.05
  lr_scheduler: cosine
  logging_steps: 10
  save_steps: 500
  grpo:
    max_steps: 60      # the 10-minute budget: 90 steps gave 0.97 held out, 60 gave 0.93 (from the same sft model's 0.70)
  tiny:
    vocab_size: 512
    pieces: atoms      # "(on-table" " b1)": an atom in two or three tokens
    hidden_size: 128
    layers: 4
    heads: 4
    max_positions: 2048  # RoPE: no weights per position; the unseen families' compact prompts run to ~1,900 tokens
eval:
  models: [base, sft, grpo, planner]   # the model before training, after sft and after grpo, and the planner's row
  max_new_tokens: 96
  limit: null
  batch_size: 64
  chunk: 256
