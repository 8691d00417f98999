# @package _global_
# The paper's Llama-3.1 baseline row: the local folder (model.path, required) evaluated as the base row, with its
# card's sampling (model=llama31_8b_instruct). Compose it with the run that holds the test sets, e.g.
#   python -m pipeline stage=all experiment=paper eval_rows=llama31_8b model.path=/models/<folder> stages=[evaluate]
defaults:
  - override /model: llama31_8b_instruct

eval:
  models: [base]
train:
  tiny: null               # no tiny stand-in: an unset model.path is refused by the base_model stage
  suggested_model: ${model.name}  # named in that message
