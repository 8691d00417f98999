# @package _global_
# The Distill-xB(30B) baselines of the paper's Table 3: "a distillation baseline constructed by collecting
# direct responses from the teacher model to the problem statements, following the conventional
# distillation method" (section 6.3). The teacher (the `llm`, served behind an OpenAI-compatible endpoint
# as in experiment=teacher_student) answers the evaluation prompt (B.2.3) of every training problem; the
# student (model.path) is fine-tuned on those answers as they are: no filter (cot.checks=record), the
# evaluation scorer's verdict is recorded in each row and counted in make_cot's stats.json.
#   python -m pipeline stage=all run=distill_4b_30b experiment=distill \
#     llm.base_url=http://localhost:8000/v1 llm.model=Qwen/Qwen3-30B-A3B-Thinking-2507 \
#     model.path=/models/Qwen3-4B-Instruct-2507
# For Distill-8B(30B): add train=qwen3_8b model.path=/models/Qwen3-8B.
defaults:
  - teacher_student
  - _self_

run: distill
stages: [report]  # and what it needs: the benchmark (eval.benchmark), sft and its data; no domain to write
gen_domains:
  source: reference            # a baseline writes no domain: the training problems come from the reference domains
cot:
  style: direct                # the teacher's direct answer to the evaluation prompt, not an alignment CoT
  checks: record               # conventional distillation keeps every answer; filter keeps only plans that succeed
  plans: [optimal]             # one answer per problem
  preference:
    pairs_per_problem: 0       # no preference pairs from direct answers
llm:
  sampling:
    max_new_tokens: 16384      # the evaluation budget (B.2.3): the teacher answers as it would be evaluated
eval:
  models: [base, sft]          # the student before and after distillation
