# The scene-graph object search kind (OrionNav on MiniGrid, pipeline/kinds/scene/): mapping, the scene graph, the
# planner loop of Algorithm 1 and its executor. Read by sample_problems, solve, make_cot and evaluate in runs with a
# family of kind scene (hashed only there). Defaults are the paper's where it gives one (metres read as cells).
view_size: 7             # the agent's egocentric view, MiniGrid's agent_view_size (odd, >= 3): the map is built from it
mapping:
  eps:                   # DBSCAN radius (cells) that associates a frame's detections with the map's instances (§IV-A2)
    large: 2.0           # furniture (the paper: 2 m for tables, doors, noticeboards)
    small: 0.5           # small objects (0.5 m for books)
    other: 1.0           # keys, balls, boxes (1 m for all other objects)
  forget_after: 3        # a mapped object cell is dropped once this many frames in a row saw it empty (ours: rides
                         # out a noisy detector's misses; 1 trusts every frame)
rooms:
  method: objects        # objects (DBSCAN on the map objects' coordinates, the paper) | connectivity (known free space
                         # split at doors); the planner's graph is built from this one, both are scored (ARI)
  eps: 3.0               # DBSCAN radius (cells) of the objects method
  min_samples: 1         # DBSCAN min_samples of the objects method (1: every object is in some room)
labeler: llm             # room labels: llm (the row is asked each new cluster's objects and the candidate labels, the
                         # paper) | prior (room-type object frequencies: the rule-based baseline, no LLM call)
graph: rooms             # what the model's prompt holds: rooms (the hierarchical scene graph) | objects (the flat object
                         # map of the Object-Map-Search ablation, with search_object instead of search_room)
object_map_share: 0.0    # the share of training queries the teacher plays on the flat object map instead (ours: a model
                         # then plans on both, so Object-Map-Search can be the same model on a flat map)
graph_style: nested      # the scene graph's JSON in the paper's prompt: nested (the paper's dict) | node_link (networkx)
explore_steps: 40        # explore_globally()'s time box in env steps (the paper: about one minute)
frontier_score: intent   # the frontier weight (§IV-C3): intent (n - alpha*d, highest: close frontiers first, what the
                         # text says alpha is for) | printed (alpha*d + n, highest, as printed: far ones first) |
                         # mexplore (m-explore's cost 3*d - n, lowest)
alpha: 2.5               # α of the frontier weight: the paper's 50 in our units (ours: its n counts costmap cells,
                         # 5 cm each, Nav2's default, and d metres; here n and d are both cells of about a metre,
                         # so 50 x 0.05 = 2.5 keeps the paper's trade of frontier size against distance)
visibility: 2            # task check after a goto: the target within this many cells (Chebyshev) and in sight
max_calls: 8             # planner calls per query before the episode ends as a failure
max_steps: 400           # env steps per query at most (a cap on the budget below)
step_budget: 3.0         # env steps per query: this many times the oracle's (a shortest path's moves, turns and door
                         # pushes, spec oracle_steps), then the episode ends as a failure (ours: tight enough that
                         # which room is searched first matters; the paper stops a run at 10 minutes)
min_steps: 30            # ... and at least this many (a query next to its target would get a few steps: ours)
search_ratio: 1.5        # the expert searches the likeliest unsearched room when its label makes the target this
                         # many times likelier than the average room type (ours), else it explores while frontiers last
history: 5               # the last commands shown in the prompt
perception: gt           # the object map's detections: gt (every visible object cell with its true class) | noisy (a
                         # detector's errors, frame by frame; the occupancy stays exact, as from depth)
noise:                   # scene.perception=noisy (pipeline/worlds/perception.py); the rates are ours, not the paper's
  miss_near: 0.05        # chance a detection next to the robot is missed in a frame ...
  miss_far: 0.35         # ... growing linearly to this at the view's edge
  small_miss: 0.15       # added for small objects (a mug is missed more often than a sofa)
  confusion: 0.1         # chance a detection gets another class of its size (a mug read as a cup)
  jitter: 0.1            # chance it lands on a neighbouring free cell
  false_positive: 0.005  # chance a free floor cell in view shows an object that is not there
time:                    # the time model (ours) that puts an episode in the paper's minutes (Fig. 12)
  call_s: 5.0            # a planner call (GPT-4-Turbo over a cloud API)
  move_s: 1.0            # a cell moved (a cell is read as a metre; a quadruped walking indoors)
  turn_s: 1.5            # a quarter turn or a door push (a 360-degree scan is 6 s)
