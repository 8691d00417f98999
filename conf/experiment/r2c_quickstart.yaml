# @package _global_
# Grid navigation after R2C on MiniGrid, offline on 2 CPU cores in under 10 minutes: single furnished rooms
# (grid_room, 7x7 and 8x8 cells with walls), the oracle's episodes on the agent's own map made into compact CoT-D
# records (one a step, every claim checked against the board), a small Llama built from scratch trained on them
# with TRL, then every row played closed loop in MiniGrid: the oracle (planner), a random legal move each turn
# (the floor), and the model before (base) and after (sft) training; grid_unseen holds out object classes
# (plant, towel) and a room type (bathroom). `python -m pipeline experiment=r2c_quickstart`.
defaults:
  - r2c_rooms        # the rooms, their bins and the game's budget (T=24, F=5)
run: r2c_quickstart
stages: [report]     # the targets; stage=all also runs what they need (evaluate's rows: base, sft, and their data)

grid:
  # The selection analysis alone (each neighbour: cell, what is there, its distance to the goal, then the move).
  # The paper's four parts (experiment=r2c_four_parts) scored 0.52 on the same episodes and compute, against
  # 0.64: the model trained from scratch often miscopied the extraction's target cells, and every later line
  # built on the wrong cells (benchmarks/r2c_step_errors.py counts the first wrong line of each held-out step).
  parts: [selection]
  subgoals: truth      # the episode's own subgoals (Table 2's "GT Goal"): the quickstart measures the low-level
                       # planner; experiment=r2c_model_subgoals has the model decompose first
cot:
  format: compact
  style: template        # CoT-D answers: the parts in grid.parts, then the move
  plans: [oracle]
  paraphrase: none
  preference:
    pairs_per_problem: 0
train:
  epochs: 8            # 6 scored 0.64 (without weight decay)
  max_length: 256
  learning_rate: 3.0e-3
  weight_decay: 1.0    # as the learning quickstart's: sft 0.74-0.85 in five training runs (init seeds 0-3, one and two
                       # threads), against 0.37-0.79 in four without it (the 0.37 run's loss stalled near 0.19)
  per_device_batch_size: 32
  gradient_accumulation_steps: 1
  warmup: 0.05
  lr_scheduler: cosine
  logging_steps: 10
  save_steps: 500
  tiny:
    vocab_size: 768    # room for every cell as one token: 1,200 rows' texts need about 180 pieces and their merges
    pieces: atoms      # "3,5" is one token, so "is 3,5 an obstacle" matches one token, not three (with the tiny chat
                       # template's fix, the four-part quickstart went from 0.34 to 0.52 with it)
    hidden_size: 128
    layers: 4
    heads: 4
    max_positions: 512
eval:
  models: [planner, random, base, sft]
  variants:            # the same trained model evaluated as R2C's Table 2 rows (pipeline/kinds/grid/published.py)
    sft+hlp: {row: sft, settings: {grid: {subgoals: model}}}                       # it decomposes first: "+ GT Seg."
    sft+hlp+noisy: {row: sft, settings: {grid: {subgoals: model, perception: noisy}}}  # and noisy perception: "Base"
  max_new_tokens: 96
  limit: null
  batch_size: 64
  chunk: 256
