# @package _global_
# Grid navigation after R2C in multi-room houses (issue 28): grid_house (12-16 cells a side, two to four rooms,
# open, closed and locked doors) for training and its held-out layouts, grid_house_unseen (held-out object classes
# and a room type) for evaluation; the r2c_quickstart's recipe otherwise. Every setting that makes the task
# harder than the rooms' is ours, chosen from `python benchmarks/r2c_difficulty.py grid_house --experiment
# r2c_houses` (docs/grid.md#houses): the target is off the first board in about 0.6 of the held-out episodes and
# a random legal move each turn succeeds about 0.13. Not yet the quickstart: the tiny model trained here in
# 6 minutes scores 0.01 (docs/grid.md#houses), below the random row. `python -m pipeline experiment=r2c_houses`.
run: r2c_houses
stage: all           # the whole chain when no stage is given (a stage=NAME on the command line wins)
families: [grid_house, grid_house_unseen]
stages: [report]     # the targets; stage=all also runs what they need (evaluate's rows: base, sft, and their data)

sample:
  counts:
    grid_house: {train: 300, eval: 90}
    grid_house_unseen: {train: 0, eval: 30}
  families:
    grid_house:
      length:            # oracle moves; under 5 a random walk finds the target half the time (r2c_difficulty)
        bins: [5, 9, 17, 49]
        train_ratio: [1, 1, 1]
    grid_house_unseen:
      length:
        bins: [5, 9, 17, 49]
        train_ratio: [1, 1, 1]
  batch: 64
grid:
  view_size: 5        # ours: MiniGrid's 7 shows the target at the first look in half the episodes
  unexplored: edge    # ours: the unexplored cells next to the known floor only (a third of the prompt's tokens)
  # The selection analysis alone (each neighbour: cell, what is there, its distance to the goal, then the move).
  # The paper's four parts (experiment=r2c_four_parts) scored 0.52 on the same episodes and compute, against
  # 0.64: the model trained from scratch often miscopied the extraction's target cells, and every later line
  # built on the wrong cells (benchmarks/r2c_step_errors.py counts the first wrong line of each held-out step).
  parts: [selection]
  subgoals: truth      # the episode's own subgoals (Table 2's "GT Goal"): the quickstart measures the low-level
                       # planner; experiment=r2c_model_subgoals has the model decompose first
  rules:
    max_steps: 48     # ours: 1.5x the longest oracle episode kept (the bins stop at 48 moves); F as the quickstart's
    max_failures: 5
cot:
  format: compact
  style: template        # CoT-D answers: the parts in grid.parts, then the move
  plans: [oracle]
  paraphrase: none
  preference:
    pairs_per_problem: 0
train:
  epochs: 8            # 6 scored 0.64 (without weight decay)
  max_length: 320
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
  max_new_tokens: 96
  limit: null
  batch_size: 64
  chunk: 256
