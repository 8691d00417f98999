# @package _global_
# R2C Table 2's "Base Model" counterpart (ours): the r2c_quickstart with noisy perception (grid.perception=noisy,
# the map built from a detector's frames: the paper's base reads RGB-D through Mask-RCNN) and the model
# decomposing the instruction first (grid.subgoals=model, no "GT Goal"). `python benchmarks/r2c_table2.py` runs it
# with the other rows of the table.
defaults:
  - r2c_quickstart
run: r2c_base
grid:
  perception: noisy
  subgoals: model
