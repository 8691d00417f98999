# @package _global_
# The r2c_quickstart on the full map (the whole room as if seen) instead of the agent's explored map.
defaults:
  - r2c_quickstart
run: r2c_full_map
grid:
  board:
    map: full
