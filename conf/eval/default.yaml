# evaluate: the models plan held-out problems; the validator scores every answer.
models: [sft]          # rows to compare: sft | dpo | cpo (that stage's model), base (model.path, or the tiny base sft built),
                       # planner (the symbolic planner: the upper reference), llm (the run's llm config as it is: an
                       # endpoint with llm=openai, recorded answers with llm=replay), or a local model folder path
baselines: [plain]     # per model row: plain | prompt_cot (a think-step-by-step instruction added) |
                       # majority (vote over k sampled answers) | pass_k (success when any of k samples succeeds)
variants: {}           # more rows: a label -> {row: an eval.models entry, settings: a partial kind group}, the same
                       # model evaluated again with those settings, e.g. {sft+hlp: {row: sft, settings: {grid:
                       # {subgoals: model}}}}: the high-level planner a row of the main table
k: 5                   # samples for majority and pass_k
sample_temperature: 0.7  # temperature of those samples (plain and prompt_cot are greedy)
prompt_cot_instruction: "Think step by step: track the state after every action and check each action's preconditions before you give the final plan."
max_new_tokens: 16384  # the paper's generation limit for real models
backend: transformers  # how model folders run: transformers (CPU or GPU) | vllm (GPU, the vllm extra)
device: auto           # transformers: auto | cpu | cuda | cuda:N (device, batch_size, chunk: speed only, not hashed)
dtype: auto
batch_size: 8          # chats per generate() call
chunk: 32              # problems per call to a model (answers are stored after each, so an interrupted run resumes)
planner_mode: ${planner.mode}   # the planner row's search (each call has planner.timeout seconds)
limit: null            # at most this many problems per family (null: all of the evaluation set)
seed: 0
benchmark: null       # a benchmark folder to evaluate on (stage=benchmark's: outputs/<run>/benchmark, or any folder with
                      # its problems.jsonl and pddl/, or a plain folder of PDDL as PlanBench and IPC ship it: a
                      # domain beside its problems, labelled by eval.labels); null: sample_problems' eval split and
                      # unseen families
labels:               # how a plain PDDL folder given as eval.benchmark is labelled: benchmark.labels' (see there),
  mode: ${benchmark.labels.mode}                  # unless set here
  timeout: ${benchmark.labels.timeout}
  fallback_mode: ${benchmark.labels.fallback_mode}
  fallback_timeout: ${benchmark.labels.fallback_timeout}
  bins: ${benchmark.labels.bins}
extract: lenient      # how the plan is read from an answer: lenient | strict (the paper's extractor: an unterminated
                      # <FINAL> block is no answer)
progress: target      # eq. 10's sets: target (the target state's predicates, static atoms left out: an answer is
                      # scored on what it can change) | paper (full states, statics included, as eq. 10 prints them;
                      # what a predicate the target leaves open holds comes from the reference plan's end state)
decoding: greedy      # greedy: plain and prompt_cot answers greedy, majority/pass_k at sample_temperature | model: every
                      # answer of the base and trained rows with the model preset's sampling (model.sampling, its card's)
