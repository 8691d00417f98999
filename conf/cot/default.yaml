# make_cot: chain-of-thought records and the training datasets (SFT and preference pairs).
format: paper          # paper (the B.2.3 prompt, thousands of tokens) | compact (init and goal atoms and a one-line system
                       # prompt, tens of tokens: for small models trained from scratch; pipeline/cot/compact.py)
style: template        # template (from the symbolic trace, no LLM) | llm (the paper's B.3.2 prompt, checked) | symbolic (states and actions only: the SymbOnly baseline) | direct (the llm answers the evaluation prompt itself: the Self-Distill / Distill-xB baselines) | plan (the plan alone, no reasoning)
plans: [optimal, ff, suboptimal]   # solution kinds that become SFT records (the paper trains on optimal and suboptimal plans)
per_problem: all       # all: a record per distinct plan of those kinds | one: one of them per problem, drawn from cot.seed
                       # (the paper's B.3.1: an example is a problem and its solution, optimal or suboptimal)
seed: 0                # phrasing, paraphrase and preference choices are drawn from it (per record)
paraphrase: template   # rewording of the user prompt's request, train split only: none | template (4 fixed rewordings) | llm (the llm rewords it per record, B.3.1; an unusable answer leaves the original, with the reason in the row)
checks: filter         # LLM answers (llm, direct) that fail a mechanical check: filter (dropped, rejected.jsonl) | record (kept, as the paper keeps every alignment; the verdict is in each row and stats.json)
example:               # the EXAMPLE reasoning the B.3.2 prompt refers to but the paper never shows (cot.style=llm)
  source: none         # none (the prompt as printed) | template (a verified template CoT of a small train problem of the same family, never the problem explained)
  steps: 4             # the example problem's optimal plan length (the closest one the family has)
template:
  alternatives: 1      # other applicable actions explored per step
  backtrack: 0.3       # share of steps with a failure-backtracking episode (when an action that breaks the plan exists)
llm:
  chunk: 16            # chats per LLM call (answers are stored after each chunk, so an interrupted run resumes)
preference:
  mix: {corrupt: 1, longer: 1, short: 1}   # weights of the rejected-answer kinds (a kind a problem lacks is skipped)
  pairs_per_problem: 1 # preference pairs per problem (distinct rejected kinds)
tokenizer: null        # tokenizer folder for the card's token statistics; null: model.path if set, else a stated fallback
card_samples: 2        # sample records shown in the dataset card
