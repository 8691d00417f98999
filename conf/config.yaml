# plan2evolve: one config for every stage. `python -m pipeline stage=NAME key=value ...`
defaults:
  - planner: lama-first   # the symbolic planner (conf/planner/): lama-first gives shorter plans than ff (benchmarks/planners.py --ipc)
  - model: default   # the base model and how it is talked to (conf/model/: the paper's Qwen3 presets)
  - llm: replay
  - gen_domains: default
  - sample: default
  - benchmark: default
  - solve: default
  - cot: default
  - train: tiny
  - eval: default
  - report: default
  - grid: default     # the grid navigation kind (R2C on MiniGrid): used by runs with a grid family
  - scene: default    # the scene-graph object search kind (OrionNav on MiniGrid): used by runs with a scene family
  - executor: local   # how stages fan out their items: local (a process pool of `workers`) | ray (docs/scaling.md)
  - _self_
  - experiment: null
  - eval_rows: null   # a paper baseline row preset (conf/eval_rows/: gpt4o, gemma3_4b, llama31_8b), over the experiment

stage: null            # which stage to run (see the README for the list)
run: default           # outputs go to <outputs_dir>/<run>/<stage>/
outputs_dir: outputs   # root of all runs
families: [blocksworld]  # task families: a folder name under domains/ or a path to a domain folder
force: false           # redo work a rerun would otherwise skip
workers: 2             # worker processes for parallel stages
plugins: []            # extra modules to import before the stage is looked up (they may register stages)
stages: null           # stage=all runs these targets and every stage they need, in chain order (null: every stage)
trust_remote_code: false  # let a model folder's own code (auto_map in config.json, modeling_*.py) run when it is loaded

hydra:
  run:
    dir: ${p2e_run_dir:${outputs_dir},${run}}   # checks run and outputs_dir before Hydra writes there
  sweep:
    dir: ${p2e_run_dir:${outputs_dir},${run}}
    subdir: multirun/${hydra.job.num}
  output_subdir: .hydra
  callbacks:
    check_jobs:   # a sweep (-m) checks every job's config before the first runs (pipeline/sweep.py)
      _target_: pipeline.sweep.CheckJobs
  job:
    name: pipeline
    chdir: false
  job_logging:
    version: 1
    formatters:
      plain:
        format: "%(message)s"
      stamped:
        format: "[%(asctime)s][%(name)s][%(levelname)s] %(message)s"
    handlers:
      console:
        class: logging.StreamHandler
        formatter: plain
        stream: ext://sys.stderr
      file:
        class: logging.FileHandler
        formatter: stamped
        filename: ${hydra.runtime.output_dir}/pipeline.log
    root:
      level: INFO
      handlers: [console, file]
    disable_existing_loggers: false
  hydra_logging:
    version: 1
    root:
      level: WARNING
    disable_existing_loggers: false
