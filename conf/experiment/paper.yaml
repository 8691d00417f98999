# @package _global_
# The paper's full experiment (Plan2Evolve, sections 6-7) on a GPU machine: Qwen3-4B writes its own
# domains and chains of thought, is fine-tuned on them and evaluated on seen and unseen families.
#   python -m pipeline stage=all experiment=paper model.path=/models/Qwen3-4B
# For P2E-8B: add train=qwen3_8b model.path=/models/Qwen3-8B. Needs the vllm extra (pip install -e ".[vllm]").
defaults:
  - override /llm: vllm        # the base model itself answers in gen_domains and make_cot (self-teaching)
  - override /train: qwen3_4b  # lr 1e-5, 5 epochs, batch 2, grad accumulation 2, Adam (B.3.2)

run: paper
families: [bw_classic, bw_hard, bw_align, prepare_experiment, reorganize_room, machine_parts_assembly]
stages: [gen_domains, sample_problems, solve, make_cot, base_model, sft, evaluate, report]

llm:
  model: ${model.path}
  sampling:
    temperature: 0.6
    top_p: 0.95
    max_new_tokens: 65536      # B.3.2: CoT generation up to 65,536 tokens
gen_domains:
  source: llm                  # generate, validate, repair and prune (B.1)
sample:
  n: 2000                      # problems per family; the paper trained on 5,807 (B.3.1) and held out 0.1
cot:
  style: llm                   # the paper's alignment prompt (B.3.2), every kept CoT verified
eval:
  models: [base, sft, planner]
  baselines: [plain]           # add majority / prompt_cot / pass_k for the paper's Table 2 rows
  backend: vllm
  max_new_tokens: 16384        # B.2.3
  limit: null
