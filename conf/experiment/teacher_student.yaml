# @package _global_
# P2ETS (section 6.3): a teacher writes the planning domains and the symbolic-language aligned chains of
# thought, with the paper's budgets; a student is fine-tuned on them and evaluated as in experiment=paper.
#   - the teacher is the `llm` of the data stages (gen_domains, make_cot), a served model behind an
#     OpenAI-compatible endpoint (the paper: Qwen3-30B-A3B-Thinking);
#   - the student is `model.path` (its preset: `model=`), trained with the `train` preset.
# Everything else (families, counts, test sets, scores, CoT prompt and example) is experiment=paper's.
#   python -m pipeline stage=all run=p2ets_4b_30b experiment=teacher_student \
#     llm.base_url=http://localhost:8000/v1 llm.model=Qwen/Qwen3-30B-A3B-Thinking-2507 \
#     model.path=/models/Qwen3-4B-Instruct-2507
# P2ETS-8B(30B): add model=qwen3_8b train=qwen3_8b model.path=/models/Qwen3-8B. Score the teacher itself with
# eval.models=[llm] (it answers through the same endpoint).
defaults:
  - paper
  - override /llm: openai      # the teacher, for gen_domains and make_cot
  - _self_

run: p2ets
llm:
  model: null                  # the teacher's name on its server: required (llm.model=...)
  max_model_len: null          # the server's own setting
  chat_template_kwargs: {}     # the server applies the teacher's template
  timeout: 3600                # the deadline of a whole answer (65,536 tokens at 20 tokens/s: 55 minutes); a hung
                               # teacher is cut sooner, after llm.read_timeout (120 s) of silence in its stream
  sampling:                    # Qwen3-30B-A3B-Thinking-2507's card: Temperature=0.6, TopP=0.95, TopK=20, MinP=0
    temperature: 0.6
    top_p: 0.95
    top_k: 20
    min_p: 0.0
    max_new_tokens: 65536      # B.3.2's CoT budget (the teacher writes the CoTs)
