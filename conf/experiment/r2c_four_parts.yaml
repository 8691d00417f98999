# @package _global_
# The r2c_quickstart with the paper's whole CoT-D (§3.2.2: key information extraction, direction judgment, target
# prediction, selection analysis, then the move) instead of the quickstart's selection analysis alone. Same
# episodes, model and epochs: what the three leading parts cost a model trained from scratch (docs/results.md's
# comparison: they lower its success).
defaults:
  - r2c_quickstart
run: r2c_four_parts
grid:
  parts: [extraction, direction, prediction, selection]
