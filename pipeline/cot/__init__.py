"""Chain-of-thought records for training: prompts, CoT writers, checks, preference pairs, the dataset card.

Modules: ``prompt`` (the paper's evaluation prompt for a problem, and its
training paraphrases), ``template`` (CoT written from the symbolic trace),
``symbolic`` (states and actions only), ``llm_cot`` (the paper's alignment
prompt answered by an LLM), ``checks`` (what can be verified mechanically in a
CoT), ``preference`` (rejected answers for preference pairs), ``card``
(dataset statistics and README).
"""
