# qwen3_8b: the paper's settings (B.3.2) for Qwen3-8B, which are those of qwen3_4b (lr 1e-5, 5 epochs,
# per-device batch 2, gradient accumulation 2, Adam). Pass model.path=<local folder of Qwen/Qwen3-8B>.
defaults:
  - qwen3_4b
  - _self_

suggested_model: Qwen/Qwen3-8B # the base model the preset was tuned for (only named in error messages)
