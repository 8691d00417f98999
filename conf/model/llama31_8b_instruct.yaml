# meta-llama/Llama-3.1-8B-Instruct: a baseline row of the paper's tables ("Llama3.1-8B"), evaluated as it is.
# Pass model.path=<its local folder>; eval_rows=llama31_8b makes it the base row of an evaluation-only run.
defaults:
  - default
  - _self_

name: meta-llama/Llama-3.1-8B-Instruct
chat_template_kwargs: {}
sampling:                  # its generation_config.json: temperature 0.6, top_p 0.9
  temperature: 0.6
  top_p: 0.9
  top_k: 0
  min_p: 0.0
