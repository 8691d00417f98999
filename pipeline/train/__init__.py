"""Training with TRL and PEFT: what every training stage shares.

The stages are configuration, data wiring and bookkeeping around TRL's own
trainers, not a training loop of our own:

- ``methods``: the registry of training methods (sft, dpo, cpo): dataset, row
  shape, row length, trainer, starting points, config block; one stage each;
- ``stage``: the stage class every method's stage is made from;
- ``settings``: checks of the ``train`` config and its mapping onto TRL's
  TrainingArguments (device, precision, optimizer, checkpoints);
- ``model``: the model a stage starts from (the base_model stage's, or an
  earlier method's), loaded as it is or for LoRA / QLoRA;
- ``data``: make_cot's datasets, measured against ``max_length``: rows too
  long are dropped and counted, never cut;
- ``driver``: one training run of a stage: resume, train, export, metrics;
- ``progress``: a progress bar with ETA driven by the trainer;
- ``report``: the losses and the loss curve;
- ``export``: the final model folder (LoRA merged into its base) with its tokenizer;
- ``card``: that folder's model card (README.md with the Hub's YAML header).
"""
