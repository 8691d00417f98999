# tiny: a random-init small Llama with a tokenizer trained on the run's own data (CPU, minutes), built by
# the base_model stage. Used by the quickstart and the tests; it is a real model trained for real, reported as
# such. The paper's settings (qwen3_4b) with what a 2-layer random model needs instead.
defaults:
  - qwen3_4b
  - _self_

method: full            # full here: a random-init model has nothing to keep, and LoRA over frozen random
                        # weights learns little (20 steps: loss 5.9 -> 5.1 with LoRA, -> 3.8 full)
max_length: 2048        # at most tiny.max_positions; make_cot's rows run to a few thousand tokens
epochs: 3
learning_rate: 2.0e-3   # a 2-layer random model needs a far larger step than a pretrained one
activation_checkpointing: false  # nothing to save on a model this small
logging_steps: 1
save_steps: 50
suggested_model: null
grpo:                   # stage grpo on the tiny model: small groups and short answers, so CPU steps take seconds
  num_generations: 8    # 4 left a third of the groups without a reward spread on the quickstart's model
  max_completion_length: 64  # a 3-5 block plan is at most ~45 tokens of the atoms tokenizer
  temperature: 0.7      # at 1.0 a sampled answer of the quickstart's sft model succeeds a third as often as greedy
  beta: 0.0             # no reference copy of the model
  learning_rate: 3.0e-5 # RL on the sft model: at 5e-4 (sft's 3e-3 scale) GRPO collapsed success to 0 in 150 steps
  per_device_batch_size: 128  # 16 prompts x 8 answers an update: at 32 (4 prompts) the updates were noise that
                        # lowered held-out success; batched generation is also ~1.6x faster per answer on CPU
  max_steps: 90         # ~3 min on 2 shared cores (11,520 answers)

tiny:                   # the model base_model builds when model.path is null (pipeline.models.tiny)
  vocab_size: 512       # BPE target; the tokenizer learns from the run's make_cot texts
  pieces: gpt2          # what BPE merges within: gpt2 (its byte-level regex) | atoms (whole parts of PDDL atoms,
                        # "(on-table" " b1)": states in a third of the tokens; the learning quickstart's)
  hidden_size: 64
  layers: 2
  heads: 4
  max_positions: 2048   # the longest sequence the model is built for (>= max_length)
  init_std: 0.02
  seed: 0
