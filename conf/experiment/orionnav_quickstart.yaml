# @package _global_
# Scene-graph object search after OrionNav on MiniGrid, offline on 2 CPU cores in under 10 minutes: houses of two
# to four rooms (scene_house), the four scenarios of §V (A short-range, B long-range, C room navigation, D dynamic),
# the expert's planner calls on the agent's own scene graph made into compact records (every claim checked against
# the graph), a small Llama built from scratch trained on them with TRL, then every row played closed loop in
# MiniGrid: the oracle with the true map (planner), the expert teacher, the Frontier-Search and Object-Map-Search
# baselines, and the model before (base) and after (sft) training. `python -m pipeline experiment=orionnav_quickstart`.
run: orionnav_quickstart
stage: all           # the whole chain when no stage is given (a stage=NAME on the command line wins)
families: [scene_house]
stages: [report]     # the targets; stage=all also runs what they need (evaluate's rows: base, sft, and their data)

sample:
  counts:
    scene_house: {train: 240, eval: 60}   # shared evenly among the scenarios A-D
  batch: 64
cot:
  format: compact
  style: template        # the reasoning's claims about the graph, then the command
  plans: [oracle]
  paraphrase: none
  preference:
    pairs_per_problem: 0
train:
  epochs: 10           # 200 queries for 14 epochs did no better (0.075 success on 40 held-out queries)
  max_length: 384
  learning_rate: 3.0e-3
  per_device_batch_size: 32
  gradient_accumulation_steps: 1
  warmup: 0.05
  lr_scheduler: cosine
  logging_steps: 10
  save_steps: 500
  tiny:
    vocab_size: 512
    hidden_size: 128
    layers: 4
    heads: 4
    max_positions: 512
eval:
  models: [planner, expert, frontier_search, object_map_search, base, sft]
  max_new_tokens: 96
  limit: null
  batch_size: 64
  chunk: 256
