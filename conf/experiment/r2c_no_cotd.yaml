# @package _global_
# R2C Table 2's "- CoT": the r2c_quickstart with answers that are the next position alone (no CoT-D).
defaults:
  - r2c_quickstart
run: r2c_no_cotd
cot:
  style: plan
