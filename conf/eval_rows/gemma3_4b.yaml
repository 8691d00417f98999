# @package _global_
# The paper's Gemma-3 baseline row: the local folder (model.path, required) evaluated as the base row, with its
# card's sampling (model=gemma3_4b_it). Compose it with the run that holds the test sets, e.g.
#   python -m pipeline stage=all experiment=paper eval_rows=gemma3_4b model.path=/models/<folder> stages=[evaluate]
defaults:
  - override /model: gemma3_4b_it

eval:
  models: [base]
train:
  tiny: null               # no tiny stand-in: an unset model.path is refused by the base_model stage
  suggested_model: ${model.name}  # named in that message
