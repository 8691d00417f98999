# @package _global_
# orionnav_quickstart with the rooms found as free-space components between doors (scene.rooms.method=connectivity)
# instead of the paper's DBSCAN on the objects' coordinates: the same queries, records and model, a scene graph whose
# rooms are the house's (ARI 1.00 with full knowledge, against 0.41 for the paper's method on these houses).
# `python -m pipeline experiment=orionnav_connectivity`.
defaults:
  - orionnav_quickstart

run: orionnav_connectivity
scene:
  rooms:
    method: connectivity
