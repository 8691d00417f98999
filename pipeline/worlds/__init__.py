"""The MiniGrid world layer the grid and scene task kinds share: houses, their env, what an agent sees and how it moves.

Neither task kind is imported here, and neither kind imports the other: both build on this layer.

- :mod:`pipeline.worlds.vocabulary`: what a house is furnished with (room types, furniture, small objects, the
  priors tying them); pure data.
- :mod:`pipeline.worlds.houses`: the EPISODE SPEC (a JSON-able dict: layout, instruction, subgoals, agent start)
  of a procedural house drawn from a seed, the full-state helpers oracles and scoring use (``full_objects``,
  ``reachable``), and :func:`~pipeline.worlds.houses.make_env`, the env of any spec.
- :mod:`pipeline.worlds.babyai`: BabyAI levels snapshotted into the same spec.
- :mod:`pipeline.worlds.objects` and :mod:`pipeline.worlds.house_env`: the house's MiniGrid object types and
  ``HouseEnv``, the env that rebuilds a spec's layout.
- :mod:`pipeline.worlds.semantic_map`: the agent's allocentric semantic map, built from MiniGrid's egocentric views
  only, and :func:`~pipeline.worlds.semantic_map.class_name`, the one place that names things.
- :mod:`pipeline.worlds.board`, :mod:`pipeline.worlds.moves`, :mod:`pipeline.worlds.paths`: the board (one code a
  cell, in the paper's 1-indexed ``[x, y]``), a move to a neighbour as MiniGrid actions and its legality, and
  breadth-first distances on a board.

The modules that import minigrid (objects, house_env, babyai, and semantic_map's readers at call time) are imported
lazily by code other task kinds load; importing this package imports nothing.
"""
