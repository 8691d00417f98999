"""Training with TRL and PEFT: what the sft, dpo and cpo stages share.

The stages are configuration, data wiring and bookkeeping around TRL's own
trainers, not a training loop of our own:

- ``settings``: checks of the ``train`` config and its mapping onto TRL's
  TrainingArguments (device, precision, optimizer, checkpoints);
- ``base_model``: where the model comes from (``model.path``, the tiny
  builder, the sft stage's output), checked before anything loads, and the
  LoRA / QLoRA / full setup;
- ``data``: the make_cot datasets, measured against ``max_length``: rows too
  long are dropped and counted, never cut;
- ``progress``: a progress bar with ETA driven by the trainer;
- ``report``: metrics.json and the loss curve;
- ``export``: the final model folder (LoRA merged into its base) with its tokenizer;
- ``driver``: one training run of a stage: resume, train, export, report.
"""
