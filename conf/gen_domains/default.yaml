# gen_domains: where each family's domain comes from, and how generated ones are checked.
source: reference      # reference (copy the family's domain.pddl) | llm (generate, validate, repair, prune) | learn (SAM from demonstrations)
max_repairs: 3         # repair rounds after the first generation
prune: true            # hill-climbing pruning of a validated LLM domain
max_prune_checks: 200  # suite runs the pruning may spend
demos: 30              # learn: demonstrations sampled and solved with the reference domain when demos.jsonl is absent
demos_seed: 0          # learn: the seed those demonstrations are drawn with
sam_regime: auto       # learn: positive (safe for any bindings, conservative deletes) | exact (classic SAM) | auto (exact for untyped domains or negative preconditions)
prompt_demos: 2        # llm: demonstrations shown in the generation prompt
prompt_examples: 2     # llm: example problems shown in the generation prompt
walk: ${sample.generic}  # folders without a generator: problems are random walks, as in sample_problems
validation:
  sampled_problems: 2  # problems drawn with the family's generator, besides its examples
  sizes: 4             # they cycle through the family's smallest sizes (the generic walk's goal atoms from 1)
  seed: 0
  timeout: 10          # seconds per planner call in the suite
  planner: ff
quality:
  problems: 100        # sampled problems for soundness and completeness (when a reference domain exists)
  timeout: 10
  seed: 1
