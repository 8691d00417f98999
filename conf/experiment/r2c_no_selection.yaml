# @package _global_
# R2C Table 2's "- SA": the r2c_quickstart with CoT-D answers without the selection analysis of the candidate moves.
defaults:
  - r2c_quickstart
run: r2c_no_selection
grid:
  parts: [extraction, direction, prediction]
