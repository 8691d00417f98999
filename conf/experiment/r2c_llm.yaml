# @package _global_
# R2C's zero-shot row (its GPT-4 setting, §4.1 and §6.5): an LLM served behind any OpenAI-compatible endpoint plays
# the quickstart's held-out rooms closed loop with the paper's prompt (the rules, the chessboard as coordinate
# sets, the subgoal, its position and the available positions, the four CoT-D parts asked for), decomposing the
# instruction first; no example, no training. `python -m pipeline experiment=r2c_llm llm.model=NAME
# llm.base_url=http://HOST:PORT/v1` (docs/grid.md#an-llm-row); the planner and random rows are its controls.
defaults:
  - r2c_rooms
  - override /llm: openai
run: r2c_llm
stages: [report]
sample:
  counts:
    grid_room: {train: 0, eval: 100}   # nothing is trained: the held-out episodes only
grid:
  parts: [extraction, direction, prediction, selection]
  subgoals: model      # the LLM decomposes the instruction, as R2C-GPT-4 does
cot:
  format: paper
  style: template
eval:
  models: [planner, random, llm]
  max_new_tokens: 512
