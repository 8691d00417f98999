# executor=ray: every stage's fan-out runs its per-item function as Ray tasks (pip install -e ".[ray]").
# Results come back in item order into the same content-keyed cache, so a stage writes the same records as with
# executor=local (docs/scaling.md). None of these keys is hashed: they change where and how fast, not what.
kind: ray              # local (a process pool of `workers` on this machine) | ray
address: null          # null: a Ray of this stage's own on this machine (all its cores; RAY_ADDRESS, when set, is
                       # joined instead) | auto: join the cluster this node is part of (`ray start --head` or
                       # `ray start --address=HEAD:6379` ran here) | HEAD:6379 | ray://HEAD:10001 (Ray Client)
num_cpus_per_task: 1   # CPUs Ray reserves for each task (a planner call is single-threaded; more for heavier items)
max_in_flight: null    # tasks submitted and not yet finished, at most (null: 2x the cluster's CPUs, read at start);
                       # results that finished behind a slower earlier item wait, at most 4x this many
max_retries: 3         # Ray resubmits a task whose worker process or node died this many times (an exception raised
                       # by the item's own code is not retried: it fails the stage, as with executor=local)
runtime_env: null      # Ray's runtime_env for the workers, e.g. {env_vars: {OMP_NUM_THREADS: "1"}} or
                       # {working_dir: .} (null: every node runs its own install of this repo, at the same path)
include_dashboard: false   # start Ray's dashboard with a local Ray (address: null); ignored when joining a cluster
