# @package _global_
# R2C Table 2's "+ GT Seg." counterpart: the r2c_quickstart (ground-truth perception) with the model decomposing
# the instruction first (it learns it from the task-decomposition rows), instead of the episode's own subgoals
# (Table 2's "GT Goal", the quickstart's setting).
defaults:
  - r2c_quickstart
run: r2c_model_subgoals
grid:
  subgoals: model
