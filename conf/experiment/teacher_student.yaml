# @package _global_
# P2ETS (the paper's teacher-student ablation, section 6.3): a teacher model writes the domains and the
# symbolic-language aligned chains of thought, a smaller student is fine-tuned on them. It is a
# composition of configs, not code:
#   - the teacher is the `llm` of the data stages (gen_domains, make_cot with cot.style=llm), here a served
#     model behind an OpenAI-compatible endpoint (the paper: Qwen3-30B-A3B-Thinking);
#   - the student is `model.path`, trained by sft (and, optionally, dpo/cpo) with a train preset.
# Usage, one run for the whole chain (paths and endpoint are yours):
#   python -m pipeline stage=all run=p2ets_4b_30b experiment=teacher_student \
#     llm.base_url=http://localhost:8000/v1 llm.model=Qwen/Qwen3-30B-A3B-Thinking-2507 \
#     model.path=/models/Qwen3-4B
# For P2ETS-8B(30B): add train=qwen3_8b model.path=/models/Qwen3-8B. The evaluate stage scores the
# student (<run>/sft/model); score the teacher in a separate run with its own llm settings.
defaults:
  - override /llm: openai   # the teacher, for gen_domains and make_cot
  - override /train: qwen3_4b  # the student's training settings (the paper's B.3.2)

cot:
  style: llm                # the teacher writes the chains of thought (not the template/symbolic styles)
# model.path (the student) stays a command-line choice: the qwen3 presets refuse to train without it.
