# @package _global_
# Scene-graph object search after OrionNav on MiniGrid, offline on 2 CPU cores, in the world of orionnav_houses
# (houses that need a map, a noisy detector, Table II's scenarios and §V-C's two settings). The expert's planner calls on the agent's own scene graph (and, for a quarter of the queries, on the flat object
# map) made into compact records, every claim checked against the graph; a small Llama built from scratch trained on
# them with TRL; then every row played closed loop in MiniGrid: the oracle with the true map (planner), the expert
# teacher, the paper's Frontier-Search, the controls (goto_if_seen, random_valid, the scripted object_map_rule), the
# model before (base) and after (sft) training, and the paper's Object-Map-Search as the same model on the flat
# object map. `python -m pipeline experiment=orionnav_quickstart`.
defaults:
  - orionnav_houses
run: orionnav_quickstart

sample:
  batch: 64
scene:
  object_map_share: 0.25 # a quarter of the training queries on the flat object map: the object_map_search row
cot:
  format: compact
  style: template        # the reasoning's claims about the graph, then the command
  plans: [oracle]
  paraphrase: none
  preference:
    pairs_per_problem: 0
train:
  epochs: 6            # ours: the quickstart stays under 10 minutes with margin
  max_length: 512      # a pre-built map of a whole house is a long prompt (the compact map: room locations only)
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
    max_positions: 768
eval:
  models: [planner, expert, frontier_search, goto_if_seen, random_valid, object_map_rule, base, sft]
  variants:
    object_map_search: {row: sft, settings: {scene: {graph: objects}}}   # the paper's: the same planner, a flat map
  max_new_tokens: 160    # a compact answer lists the unsearched rooms: up to 11 ids in a pre-built house
  limit: null
  batch_size: 64
  chunk: 256
