# @package _global_
# The rooms of R2C on MiniGrid, the small sanity world: single furnished rooms (grid_room, 7x7 and 8x8 cells with
# walls; grid_unseen holds out object classes, plant and towel, and a room type, bathroom), their length bins and
# the game's budget, played by the controls alone: the oracle (planner, 1.00) and a random legal move each turn
# (the floor). r2c_quickstart trains a model on them and r2c_llm asks a served one.
# `python -m pipeline experiment=r2c_rooms`.
run: r2c_rooms
stage: all           # the whole chain when no stage is given (a stage=NAME on the command line wins)
families: [grid_room, grid_unseen]
stages: [report]     # the targets; stage=all also runs what they need

sample:
  counts:
    grid_room: {train: 1200, eval: 100}   # 600 episodes scored the same (0.52) with the four-part CoT-D
    grid_unseen: {train: 0, eval: 40}
  families:
    grid_room:
      length:            # oracle moves: an agent that starts next to its target (0 moves) is no episode
        bins: [1, 3, 5, 7, 13]
        train_ratio: [1, 1, 1, 1]
    grid_unseen:
      length:
        bins: [1, 3, 5, 7, 13]
        train_ratio: [1, 1, 1, 1]
  batch: 64
grid:
  rules:
    # conf/grid's T=120 (ours; the paper keeps ALFRED's limits, F=10) is for large houses: in a room of 5x5 free
    # cells a random walk finds its target within 120 moves 70% of the time, which would make the floor look like
    # planning. T=24 is about three times the longest oracle episode here.
    max_steps: 24
    max_failures: 5
eval:
  models: [planner, random]
