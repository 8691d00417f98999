# @package _global_
# The paper's protocol (Plan2Evolve, sections 6-7, appendix B) on a GPU machine: Qwen3-4B-Instruct-2507
# writes its own domains and symbolic-language aligned chains of thought, is fully fine-tuned on them, and
# is evaluated on the paper's fixed test sets of the reference domains, scored as its Table 1 is.
#   python -m pipeline stage=all experiment=paper model.path=/models/Qwen3-4B-Instruct-2507
# P2E-8B: add model=qwen3_8b train=qwen3_8b model.path=/models/Qwen3-8B (YaRN in its config.json for the
# 65,536-token CoT budget; ZeRO-3: see conf/train/qwen3_8b.yaml). Needs the vllm extra.
# Where the paper is ambiguous, the choice is said here and the other reading is one key away (docs/paper-experiment.md:
# "The paper's protocol").
defaults:
  - override /model: qwen3_4b_instruct_2507  # the paper's "Qwen3-4B" (non-thinking; its card's sampling)
  - override /llm: vllm        # the base model itself answers in gen_domains and make_cot (self-teaching)
  - override /train: qwen3_4b  # full fine-tuning, lr 1e-5, 5 epochs, batch 2, accumulation 2, Adam (B.3.2)

run: paper
# Trained on the three Blocks World families (B.3.1); the unseen families are only evaluated, on the
# benchmark stage's fixed sets (benchmark.sets draws all six, whatever `families` lists).
families: [bw_classic, bw_hard, bw_align]
stages: [gen_domains, report]  # the targets; stage=all also runs what they need (benchmark, sft and its data)

llm:
  model: ${model.path}
  max_model_len: 73728         # the CoT budget and its prompt (train.max_length); the model holds 262,144
  chat_template_kwargs: ${model.chat_template_kwargs}
  sampling:                    # the model card's sampling (the paper names no decoding settings)
    temperature: ${model.sampling.temperature}
    top_p: ${model.sampling.top_p}
    top_k: ${model.sampling.top_k}
    min_p: ${model.sampling.min_p}
    max_new_tokens: 65536      # B.3.2: CoT generation up to 65,536 tokens
gen_domains:
  source: llm                  # generate, validate, repair and prune (B.1)
train:
  # Ours: the paper gives batch 2 x accumulation 2 per device, not its GPUs. Full fine-tuning with 73,728-token
  # rows needs ZeRO-3 over several: one machine of 8 GPUs (its num_processes: 8), 2 x 2 x 8 = 32 rows a step.
  # One GPU: experiment=paper_1gpu. Launch sft with it (docs/training.md "Many GPUs").
  accelerate_config: conf/accelerate/deepspeed_zero3.yml
sample:
  counts:                      # B.3.1: training examples per family and the 0.1 eval-loss holdout
    bw_classic: {train: 2038, eval: 227}   # the paper's "Blocks World Reorder" row: bw_classic's problems
    bw_hard: {train: 3048, eval: 340}
    bw_align: {train: 719, eval: 80}
  eval_lengths: train          # the holdout is a random 10% (eval loss only): shaped like the training data
  allow_shortfall: false       # the paper's counts exactly, or the stage fails naming family, bin and shortfall
  benchmark_holdout: true      # ours: no training draw is a renaming of a test problem (the paper does not say it checked)
cot:
  style: llm                   # the paper's alignment prompt (B.3.2)
  checks: record               # keep every alignment, as the paper does; record what the checks say (paper_verified filters)
  example:
    source: template           # B.3.2's prompt refers to an "EXAMPLE reasoning" it never shows: a verified template
    steps: 4                   # CoT of a ~4-step train problem of the same family (source=none: the prompt as printed)
  paraphrase: llm              # B.3.1: the request reworded dynamically by the base model, per record
  per_problem: one             # an example is a problem and one solution, optimal or suboptimal (B.3.1)
eval:
  models: [base, sft, planner]
  baselines: [plain]           # add majority / prompt_cot / pass_k for the paper's Table 2 rows
  backend: vllm
  max_new_tokens: 16384        # B.2.3
  limit: null
  benchmark: ${outputs_dir}/${run}/benchmark   # the fixed test sets of B.2.1, drawn by this run's benchmark stage
  extract: strict              # B.2.3's extractor: an unterminated <FINAL> is no answer (lenient: the tolerant reader)
  progress: paper              # eq. 10 on full states, statics included, as B.2.4 prints the sets (target: the
                               # target's predicates only; docs/paper-experiment.md lists each family's floor under both)
  decoding: model              # the model card's sampling for every answer (greedy: plain answers greedy)
report:
  overall: pooled              # the paper's Overall (Tables 1, 5-7): problems pooled ...
  overall_exclude: [bw_classic]  # ... over BW Hard, BW Align and the unseen families (BW Classic is not in it)
