# @package _global_
# A GPT-4o-class served model as the row of an evaluation-only run (the paper's GPT-4o in Tables 1, 5-7): the
# llm row answers through an OpenAI-compatible endpoint. Both placeholders must be set: either unset stops the
# run before its first stage:
#   python -m pipeline stage=all experiment=paper eval_rows=gpt4o llm.model=gpt-4o \
#     llm.base_url=https://api.openai.com/v1 stages=[evaluate]      (the key in $OPENAI_API_KEY)
# The run's llm is this endpoint for every stage that generates: run the data stages in a run of their own.
defaults:
  - override /llm: openai

llm:
  model: null              # the served model's name: required (refused before the first stage)
  base_url: null           # the endpoint: required (refused before the first stage)
eval:
  models: [llm]
