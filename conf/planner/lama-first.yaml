# The ff settings (planner/ff.yaml) with LAMA's first plan: the default, as it gives shorter plans than ff at
# comparable time on IPC domains (benchmarks/planners.py --ipc, docs/benchmarks.md#planners).
defaults:
  - ff
  - _self_

mode: lama-first
