# executor=local (the default): every stage's fan-out runs on a process pool of `workers` processes (a root key) on
# this machine; the pool's workers die with the stage. Ray's keys come from ray.yaml so that every run's config
# has the same keys; the local executor reads none of them.
defaults:
  - ray
  - _self_
kind: local            # local | ray (executor=ray selects ray.yaml; see it for the Ray keys)
