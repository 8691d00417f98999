# The ff settings (planner/ff.yaml) with the optimal search.
defaults:
  - ff
  - _self_

mode: optimal
