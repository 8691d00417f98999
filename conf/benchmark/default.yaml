# benchmark: the paper's fixed test sets (B.2.1), drawn once by seed on each family's REFERENCE domain
# (domains/<family>/domain.pddl, whatever gen_domains.source is), for any run or model to be evaluated on:
#   python -m pipeline stage=benchmark run=bench      then      eval.benchmark=outputs/bench/benchmark
# Drawing uses sample's machinery (labeler, timeouts, batch, dedupe); the counts, lengths and seed are these.
seed: 0
bins: [0, 10, 20, 30, .inf]   # lengths: uniform spreads a set evenly over these bins (the paper's four intervals)
max_length: 60                # ... up to this optimal length (30+ holds 30-60)
sets:                         # family -> n (task types at random) or per_task_type (drawn apart); lengths: uniform | family
  bw_classic: {n: 100, per_task_type: null, lengths: family}   # roughly normal over 0-20 (family.yaml's length)
  bw_hard: {n: null, per_task_type: {stack: 200, unstack: 200, reorder: 200}, lengths: uniform}
  bw_align: {n: 200, per_task_type: null, lengths: uniform}
  prepare_experiment: {n: 200, per_task_type: null, lengths: uniform}
  reorganize_room: {n: 200, per_task_type: null, lengths: uniform}
  machine_parts_assembly: {n: 200, per_task_type: null, lengths: uniform}
folder: null                  # a plain PDDL folder to import instead of drawing the sets: a domain file (recognised by
                              # its (define (domain ...)) beside its problems (IPC: domain.pddl, domain_pNN.pddl or
                              # pNN-domain.pddl per problem; PlanBench: generated_domain.pddl and instance-N.pddl)
labels:                       # how such a folder's problems are labelled (eval.benchmark=<plain folder> too)
  mode: optimal               # per problem: this search first; an optimal mode's plan is the reference (optimal)
  timeout: 10                 # seconds for it per problem
  fallback_mode: ff           # no plan in time: this planner's plan is the reference (best-known); none: reference none
  fallback_timeout: 10
  bins: ${benchmark.bins}     # the length bins of the labelled problems
