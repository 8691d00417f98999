# hydra/launcher=slurm: every job of a sweep (`python -m pipeline -m ...`) becomes one task of a Slurm job array,
# submitted by Hydra's own submitit launcher (pip install -e ".[slurm]"; docs/sweeps.md). Each job runs
# `python -m pipeline` with its own overrides on a node, in its own run folder (pipeline/sweep.py), so the
# outputs_dir must be on a filesystem the nodes share. Any key here can be set on the command line:
# `hydra.launcher.partition=gpu hydra.launcher.timeout_min=720`.
defaults:
  - submitit_slurm     # the plugin's schema (hydra_plugins.hydra_submitit_launcher.config.SlurmQueueConf)
  - _self_

_target_: hydra_plugins.hydra_submitit_launcher.submitit_launcher.SlurmLauncher
partition: null        # the Slurm partition (sbatch --partition); null: the cluster's default partition
account: null          # the account the hours are charged to (sbatch --account), where the cluster asks for one
qos: null              # the quality of service (sbatch --qos), where the cluster uses them
timeout_min: 720       # wall-clock limit of one job in minutes (sbatch --time): stage=all on the paper's scale
                       # (solve, SFT/DPO of a 4B model, evaluation) on one GPU; a data-only sweep needs far less
gpus_per_node: 1       # GPUs for one job (sbatch --gpus-per-node): 0 for the data stages (gen_domains to make_cot)
                       # with llm=replay; 1 trains and evaluates a 4B model (train=qwen3_4b_lora fits one 80 GB GPU)
tasks_per_node: 1      # one `python -m pipeline` process per job: a stage fans out its own items over `workers`
cpus_per_task: 16      # CPU cores for one job (sbatch --cpus-per-task): set `workers` to the same number so the
                       # process pool of sample_problems and solve uses them (workers=16 on the command line)
mem_gb: 64             # memory for one job in GB (sbatch --mem): planners and data stages need a few GB; a 4B model's
                       # training and evaluation need host memory for loading the weights
array_parallelism: 16  # jobs of the array running at once (sbatch --array=0-N%16); the rest wait in the queue
max_num_timeout: 2     # times a job that reached timeout_min is requeued: the requeued job reruns its command, and
                       # every stage resumes from its cached records and training from its last checkpoint
signal_delay_s: 120    # seconds before the time limit Slurm signals the job, so submitit can requeue it
submitit_folder: ${hydra.sweep.dir}/.submitit/%j   # submitit's job scripts, pickles and Slurm logs (%j: the job id)
setup: null            # shell lines run before the job in the sbatch script, e.g. ["module load cuda/12.4",
                       # "source /shared/plan2evolve/.venv/bin/activate"]; null: the submitting shell's Python is used
additional_parameters: {}   # other sbatch options by their long name, e.g. {constraint: h100, mail-type: END}
