# gen_domains: where each family's domain comes from, and how generated ones are checked.
source: reference      # reference (copy the family's domain.pddl) | llm (generate, validate, repair, prune) | learn (SAM from demonstrations)
max_repairs: 3         # repair rounds after the first generation
prune: true            # hill-climbing pruning of a validated LLM domain
max_prune_checks: 200  # suite runs the pruning may spend
demos: 30              # learn: demonstrations sampled and solved with the reference domain when demos.jsonl is absent
sam_regime: auto       # learn: positive (safe for any bindings, conservative deletes) | exact (classic SAM) | auto (exact for untyped domains or negative preconditions)
prompt_demos: 2        # llm: demonstrations shown in the generation prompt
validation:
  sampled_problems: 2  # problems drawn with the family's generator, besides its examples
  timeout: 10          # seconds per planner call in the suite
  planner: ff
quality:
  problems: 100        # sampled problems for soundness and completeness (when a reference domain exists)
  timeout: 10
  seed: 1
