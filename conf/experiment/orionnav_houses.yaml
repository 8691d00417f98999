# @package _global_
# The scene world the OrionNav experiments share (the base of orionnav_quickstart and orionnav_llm): houses that need a
# map (scene_house: 25-32 cells, 6-11 rooms whose types repeat), a noisy detector, the scenarios of Table II (A, B, C)
# and both settings of §V-C (prebuilt, scratch), a step budget of 3x the oracle's (conf/scene). On its own
# (`python -m pipeline experiment=orionnav_houses`, about a minute) it plays the scripted rows and controls on the
# held-out queries; the experiments built on it add their model rows.
run: orionnav_houses
stage: all           # the whole chain when no stage is given (a stage=NAME on the command line wins)
families: [scene_house]
stages: [report]     # the targets; stage=all also runs what they need
scene:
  perception: noisy      # the detector's errors (conf/scene noise); the occupancy stays exact
  explore_steps: 20      # ours: a step budget of 3x the oracle's is a few time boxes; the planner decides more often
  max_calls: 12
sample:
  counts:
    scene_house: {train: 240, eval: 60}   # shared evenly among the five scenarios
eval:
  models: [planner, expert, frontier_search, goto_if_seen, random_valid, object_map_rule]
