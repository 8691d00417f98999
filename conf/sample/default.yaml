# sample_problems: problems per family with plan-length control.
n: 200                 # problems per family (train + eval)
counts: {}             # per family name, its own counts instead of n and eval_ratio: {bw_hard: {train: 3048, eval: 340}}
families: {}           # per family name, sizes and length (family.yaml's form) replacing the folder's when sampling:
                       # {bw_classic: {sizes: {min: 3, max: 5}, length: {max: 12, bins: [0, 4, 8, 12], train_ratio: [1, 2, 1]}}}
seed: 0
eval_ratio: 0.1        # share of a seen family's problems held out for evaluation
bins: [0, 10, 20, 30, .inf]   # plan-length bin edges: [0,10) [10,20) [20,30) [30,inf) (a family.yaml's length may give its own)
train_ratio: [6, 2, 1, 1]     # training problems per bin (the paper's 6:2:1:1); evaluation is uniform
eval_lengths: uniform  # the eval split over the bins (unless family.yaml gives eval_ratio): uniform | train (as train_ratio:
                       # a random holdout, the paper's eval-loss split when eval.benchmark evaluates)
max_draws_per_problem: 25     # draw budget: at most n * this draws per family
give_up_after: 300     # stop a family after this many draws in a row that fill no bin
batch: 8               # draws handed to the workers at a time (it changes the draws: sizes are steered batch by batch)
dedupe: renaming       # exact | renaming (also drops problems equal up to renaming objects)
holdout: exact         # what keeps eval apart from train: exact (no problem in both; dedupe sees to it) | renaming (no
                       # eval problem is a renaming of a train one, even when dedupe=exact keeps several renamings
                       # in train; eval keeps one problem per renaming class)
benchmark_holdout: false  # true: the benchmark stage runs first and every draw that is a renaming of one of its problems
                       # is rejected (in_benchmark), so no test problem is in training (experiment=paper sets it)
allow_shortfall: true  # false: a bin short of its quota fails the stage (naming family, bin and shortfall) rather than
                       # a warning; experiment=paper sets false, so its counts are the paper's or the run stops
labeler: optimal       # planner mode that labels optimal lengths, for families whose family.yaml names none
optimal_timeout: 10    # seconds for the optimal planner per draw
fallback_mode: lama    # when the optimal budget runs out: best plan of this planner, optimal=false
fallback_timeout: 10
generator_timeout: 10  # seconds a family's generator may take for one draw; past it the draw is rejected (timeout)
generic:               # families without a generator: random walks from an example problem
  goal_atoms: {min: 1, max: 12}   # size knob: atoms of the goal's predicates the walk must make true
  max_walk: 400        # steps at most per walk
  pre_walk: 30         # the initial state is reached from the example's by a random walk of 0..this many steps
