# The grid navigation kind (R2C on MiniGrid, pipeline/kinds/grid/): what the agent sees, the environment filter,
# the game rules and the CoT-D records. Read by sample_problems, solve, make_cot and evaluate in runs with a
# family of kind grid (hashed only there). Defaults are the paper's where it gives one.
look_around: true      # the agent turns a full circle in place before the first turn (a FILM-style start; false: the
                       # first board is the first view alone)
view_size: 7           # the agent's egocentric view, MiniGrid's agent_view_size (odd, >= 3): all the map is built from
board:
  scale: 1             # semantic-map pixels per board cell before max-pooling (the paper's M/W = 320/64 = 5; a MiniGrid
                       # cell is one agent step, so W is the house's width in cells)
  dilation: 0          # δ: obstacles grown by this many map pixels before pooling (0 on MiniGrid: the agent fills exactly
                       # one cell, and δ >= 1 at scale 1 would close every door)
  map: explored        # explored (the agent's own map, the paper) | full (the whole house as if seen: ours, no row
                       # of the paper)
  keep: relevant       # relevant (only the subgoal's object is named, the others are obstacles; the paper) | all
rules:                 # the game rules the prompt states (R2C §3.1.3)
  max_steps: 120       # T: moves asked at most per episode (ours: the paper keeps ALFRED's limits and prints no T)
  max_failures: 10     # F: failed moves (illegal, unparsable) that end an episode (ALFRED's failure limit, 10)
  history: 5           # τ: the last successful moves shown
parts: [extraction, direction, prediction, selection]   # CoT-D parts of template answers (cot.style=template); without
                       # selection is Table 2's "- SA"; cot.style=plan answers the coordinates only ("- CoT")
unexplored: all        # the unexplored cells the prompt lists (moving into one is a failed move, and the board text
                       # leaves free and unexplored cells alike unlisted): all | edge (those next to the known floor:
                       # all a move and the distances to the frontier depend on; ours, far shorter in houses) | none
decomposition: true    # make_cot also writes one task-decomposition record per problem (instruction -> subgoals)
subgoals: model        # evaluate's subgoals: model (the row decomposes the instruction first, as R2C's LLM does; its
                       # subgoals are checked before they are used) | truth (the episode's own: Table 2's "GT Goal")
perception: gt         # what the map is built from: gt (MiniGrid's own view: the paper's "+GT Seg." rows) | noisy (a
                       # detector's errors, frame by frame: the counterpart of its Mask-RCNN "Base" row)
noise:                 # grid.perception=noisy (pipeline/worlds/perception.py); the rates are ours, not the paper's
  miss_near: 0.05      # chance an object next to the agent is not seen in a frame ...
  miss_far: 0.4        # ... growing linearly to this at the view's edge
  confusion: 0.1       # chance a seen object gets another class (another colour, another furniture type)
  false_positive: 0.01 # chance a free floor cell in view shows an object that is not there
