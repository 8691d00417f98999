# make_cot: chain-of-thought records and the training datasets (SFT and preference pairs).
style: template        # template (from the symbolic trace, no LLM) | llm (the paper's B.3.2 prompt, verified) | symbolic (states and actions only: the SymbOnly baseline)
plans: [optimal, ff, suboptimal]   # solution kinds that become SFT records (the paper trains on optimal and suboptimal plans)
seed: 0                # phrasing, paraphrase and preference choices are drawn from it (per record)
paraphrase: template   # rewording of the user prompt's request, train split only: none | template | llm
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
