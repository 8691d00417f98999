# @package _global_
# The quickstart: every stage of the spine, offline, small, on 2 CPU cores in about 10 minutes.
# `python -m pipeline` with no arguments runs it (stage=all experiment=quickstart run=quickstart).
# Curated domains (gen_domains.source=reference), template CoT, the tiny model (train=tiny):
# a 2-layer random-init Llama trained for real on the run's own data. Its numbers are what such a
# model does after a few minutes of CPU training, next to the planner's upper reference row.
run: quickstart
families: [bw_classic, prepare_experiment, reorganize_room, machine_parts_assembly]
stages: [gen_domains, sample_problems, solve, make_cot, base_model, sft, evaluate, report]

sample:
  n: 30                # bw_classic: 27 train + 3 eval problems; each unseen family: 30 problems (eval.limit of them scored)
  optimal_timeout: 5
  fallback_timeout: 5
solve:
  variants: 1
planner:
  timeout: 10          # per call of solve and of evaluate's planner row
cot:
  template:
    alternatives: 0    # shorter answers for a 2-layer model: plan explanation, state checks, some backtracking
    backtrack: 0.3
train:
  epochs: 12           # the 2-layer model needs many passes over ~50 rows (loss 6.8 -> about 1.4)
  max_length: 4096     # longer rows are dropped and counted (the card and sft/metrics.json say how many)
  tiny:
    vocab_size: 2048   # a larger vocabulary makes the PDDL-heavy prompts shorter in tokens
    max_positions: 4096
eval:
  models: [base, sft, planner]   # the tiny model before and after training, and the planner's reference row
  max_new_tokens: 1536
  limit: 6             # problems per family
  batch_size: 16
