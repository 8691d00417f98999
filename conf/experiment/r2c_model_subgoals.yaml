# @package _global_
# The r2c_quickstart with the model decomposing the instruction first (the trained model learns it from the
# task-decomposition rows), instead of the episode's own subgoals (Table 2's "GT Goal", the quickstart's setting).
defaults:
  - r2c_quickstart
run: r2c_model_subgoals
grid:
  subgoals: model
