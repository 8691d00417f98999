"""A progress bar with ETA for training, driven by the trainer's callbacks.

transformers' own tqdm bar is switched off (``disable_tqdm``) so training shows
the same rich bar as every other stage, here with the latest loss in its
label. The bar starts at the resumed step, so its ETA counts only the steps
left. Each logged loss also goes to the log (file and console), which is what
remains when the output is not a terminal.
"""

from __future__ import annotations

import logging

from transformers import TrainerCallback

from pipeline.progress import make_progress

log = logging.getLogger("pipeline.train")


class ProgressBar(TrainerCallback):
    def __init__(self, description: str):
        self.description = description
        self._progress = None
        self._task = None

    def on_train_begin(self, args, state, control, **kwargs):
        if not state.is_world_process_zero:
            return
        self._progress = make_progress()
        self._progress.start()
        self._task = self._progress.add_task(
            self.description, total=state.max_steps, completed=state.global_step, rate=""
        )

    def on_step_end(self, args, state, control, **kwargs):
        if self._progress is not None:
            self._progress.update(self._task, completed=state.global_step)
            speed = self._progress.tasks[self._task].speed
            if speed:
                self._progress.update(self._task, rate=f"{speed:.2f} steps/s")

    def on_log(self, args, state, control, logs=None, **kwargs):
        if not state.is_world_process_zero or not logs:
            return
        if "loss" in logs:
            log.info(
                "%s step %d/%d: loss %.4f", self.description, state.global_step, state.max_steps, float(logs["loss"])
            )
            if self._progress is not None:
                self._progress.update(self._task, description=f"{self.description} loss {float(logs['loss']):.3f}")
        elif "eval_loss" in logs:
            log.info("%s step %d: eval loss %.4f", self.description, state.global_step, float(logs["eval_loss"]))

    def on_train_end(self, args, state, control, **kwargs):
        self.close()

    def close(self) -> None:
        if self._progress is not None:
            self._progress.stop()
            self._progress = None
