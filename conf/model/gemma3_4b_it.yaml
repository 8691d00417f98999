# google/gemma-3-4b-it: a baseline row of the paper's Tables 1 and 5-7 ("Gemma3-4B"), evaluated as it is.
# Pass model.path=<its local folder>; eval_rows=gemma3_4b makes it the base row of an evaluation-only run.
defaults:
  - default
  - _self_

name: google/gemma-3-4b-it
chat_template_kwargs: {}
sampling:                  # its generation_config.json: top_k 64, top_p 0.95; temperature 1.0 (Gemma 3's guidance)
  temperature: 1.0
  top_p: 0.95
  top_k: 64
  min_p: 0.0
