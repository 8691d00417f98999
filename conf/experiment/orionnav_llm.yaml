# @package _global_
# OrionNav's own setting: a pretrained LLM as the zero-shot planner and room labeller (the paper's GPT-4-Turbo), served
# behind any OpenAI-compatible endpoint, plays the held-out queries of orionnav_houses closed loop with the paper-format
# prompt (the primitives' documentation, the scene graph as JSON, the rooms searched, the frontiers left, the
# history, the feedback), no example, no training. `python -m pipeline experiment=orionnav_llm llm.model=NAME
# llm.base_url=http://HOST:PORT/v1` (docs/scene.md#an-llm-row); the planner, expert and control rows beside it.
defaults:
  - orionnav_houses
  - override /llm: openai
run: orionnav_llm
sample:
  counts:
    scene_house: {train: 0, eval: 25}   # nothing is trained: the held-out queries only
scene:
  labeler: llm           # the row labels each new room too, as the paper's LLM does
cot:
  format: paper
  style: template
eval:
  models: [planner, expert, goto_if_seen, random_valid, llm]
  max_new_tokens: 512
