# The ff settings (planner/ff.yaml) with the pyperplan search.
defaults:
  - ff
  - _self_

mode: pyperplan
