# @package _global_
# Scene-graph object search after OrionNav on MiniGrid, offline on 2 CPU cores: houses that need a map (scene_house:
# 25-32 cells, 6-11 rooms whose types repeat), a noisy detector, the scenarios of Table II (A short-range, B
# long-range, C room navigation) and both settings of §V-C (prebuilt, scratch), a step budget of 3x the oracle's.
# The expert's planner calls on the agent's own scene graph (and, for a quarter of the queries, on the flat object
# map) made into compact records, every claim checked against the graph; a small Llama built from scratch trained on
# them with TRL; then every row played closed loop in MiniGrid: the oracle with the true map (planner), the expert
# teacher, the paper's Frontier-Search, the controls (goto_if_seen, random_valid, the scripted object_map_rule), the
# model before (base) and after (sft) training, and the paper's Object-Map-Search as the same model on the flat
# object map. `python -m pipeline experiment=orionnav_quickstart`.
run: orionnav_quickstart
stage: all           # the whole chain when no stage is given (a stage=NAME on the command line wins)
families: [scene_house]
stages: [report]     # the targets; stage=all also runs what they need (evaluate's rows: base, sft, and their data)

sample:
  counts:
    scene_house: {train: 240, eval: 60}   # shared evenly among the five scenarios
  batch: 64
scene:
  perception: noisy      # the detector's errors (conf/scene noise); the occupancy stays exact
  explore_steps: 20      # ours: a step budget of 3x the oracle's is a few time boxes; the planner decides more often
  max_calls: 12
  object_map_share: 0.25 # a quarter of the training queries on the flat object map: the object_map_search row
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
  models: [planner, expert, frontier_search, goto_if_seen, random_valid, object_map_rule, base, sft]
  variants:
    object_map_search: {row: sft, settings: {scene: {graph: objects}}}   # the paper's: the same planner, a flat map
  max_new_tokens: 96
  limit: null
  batch_size: 64
  chunk: 256
