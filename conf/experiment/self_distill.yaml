# @package _global_
# The Self-Distill baseline of the paper's Table 2 (Qwen3-4B (Self-Distill)): the base model answers the
# evaluation prompt (B.2.3) of every training problem directly, without an alignment prompt, and is
# fine-tuned on its own answers. Everything else is experiment=paper (models, problems, training, test sets).
#   python -m pipeline stage=all experiment=self_distill model.path=/models/Qwen3-4B-Instruct-2507
# Reading: the paper says only "refines the model using its own high-confidence outputs" (section 6). We keep
# the answers the evaluation's scorer accepts (cot.checks=filter: the plan succeeds), the plainest confidence
# there is for a plan; cot.checks=record trains on every answer (each row still carries the verdict).
defaults:
  - paper
  - _self_

run: self_distill
stages: [report]  # and what it needs: the benchmark (eval.benchmark), sft and its data; no domain to write
gen_domains:
  source: reference            # a baseline writes no domain: the training problems come from the reference domains
cot:
  style: direct                # the llm (here the base model itself) answers the evaluation prompt; no CoT prompt
  checks: filter               # keep only answers whose plan succeeds (see above); record: keep all
  plans: [optimal]             # one answer per problem: the plan kinds only pick which problems have a solution
  preference:
    pairs_per_problem: 0       # no preference pairs from direct answers
llm:
  sampling:
    max_new_tokens: 16384      # the evaluation budget (B.2.3): the model answers as it is evaluated
eval:
  models: [base, sft]
