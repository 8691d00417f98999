# The ff settings (planner/ff.yaml) with the lama search.
defaults:
  - ff
  - _self_

mode: lama
