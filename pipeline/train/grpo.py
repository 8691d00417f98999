"""grpo: reinforcement learning with the validator as the reward (TRL's GRPOTrainer).

The paper's "CPO" is Constrained Policy Optimization, an RL method (our ``cpo``
stage is TRL's Contrastive Preference Optimization). This stage is the RL side:
GRPO samples ``num_generations`` answers per train-split prompt of make_cot's
SFT dataset and scores each with our validator, in the training process (no
subprocess per answer; :func:`pipeline.evaluation.scoring.score` on a
:class:`~pipeline.pddl.ground.StripsTask` built once per problem):

    reward = w_success * success + w_progress * progress_score - lambda * cost

``success`` is eq. 9 and ``progress_score`` eq. 10 of the paper (against the
problem's target state; 0 for an answer that gives no plan). ``cost`` prices the answers a planner must not give:
``unparsable`` (no <FINAL> block, or no step read from it), ``invalid`` (a step
whose preconditions fail: the validator's first_invalid_step) and
``over_budget`` (the answer ran into max_completion_length, so it was cut).

The constrained-policy reading of the paper's CPO is ``lagrangian.enabled``:
maximise E[success + progress] subject to E[cost] <= d, by a Lagrangian whose
weight lambda follows dual ascent after every batch of scored answers,
``lambda <- max(0, lambda + lr * (mean cost - d))``, starting at ``cost.weight``.
Without it, lambda stays ``cost.weight`` (a fixed penalty).
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass

from pipeline.errors import InputFileError
from pipeline.evaluation.scoring import score
from pipeline.pddl.plan_text import extract_final
from pipeline.stages.sample_problems import SampleProblems

log = logging.getLogger("pipeline.train")


@dataclass(frozen=True)
class Weights:
    """The reward's terms (train.grpo.reward) and the cost of each kind of bad answer (train.grpo.cost)."""

    success: float = 1.0
    progress: float = 1.0
    invalid: float = 1.0
    unparsable: float = 1.0
    over_budget: float = 1.0

    @classmethod
    def from_block(cls, block) -> Weights:
        r, c = block.reward, block.cost
        return cls(r.success, r.progress, c.invalid, c.unparsable, c.over_budget)


@dataclass(frozen=True)
class Scored:
    """One answer's reward terms, before they are weighed."""

    success: bool
    progress: float
    unparsable: bool
    invalid: bool
    over_budget: bool

    def cost(self, w: Weights) -> float:
        return w.unparsable * self.unparsable + w.invalid * self.invalid + w.over_budget * self.over_budget

    def reward(self, w: Weights, cost_weight: float) -> float:
        return w.success * self.success + w.progress * self.progress - cost_weight * self.cost(w)


def score_answer(task, target, text: str, tokens: int, budget: int, extract: str = "lenient") -> Scored:
    """Score one answer with the validator. ``tokens``: its length; at ``budget`` tokens it was cut off."""
    s = score(task, text, target, extract)
    final = extract_final(text, extract)
    # No <FINAL> block, or a block the plan parser reads no step from (and the goal did not already hold).
    unparsable = final is None or (not s["plan"] and not s["success"])
    return Scored(
        success=bool(s["success"]),
        # An answer without a plan is credited no progress: eq. 10 of the initial state would pay the policy
        # for saying nothing (0.5 on a two-block problem, more than one good step earns).
        progress=0.0 if unparsable else float(s["progress_score"]),
        unparsable=unparsable,
        invalid=s["first_invalid_step"] is not None,
        over_budget=tokens >= budget,
    )


class DualAscent:
    """The Lagrangian weight on the cost: dual ascent on the constraint E[cost] <= d."""

    def __init__(self, weight: float, d: float, lr: float, enabled: bool):
        self.weight = float(weight)
        self.d = float(d)
        self.lr = float(lr)
        self.enabled = bool(enabled)
        self.trace: list[dict] = []  # after every update: the step, the batch's mean cost, the new weight

    def update(self, mean_cost: float, step: int) -> float:
        """Raise the weight while the constraint is violated (mean cost > d), lower it (not below 0) when slack."""
        if self.enabled:
            self.weight = max(0.0, self.weight + self.lr * (mean_cost - self.d))
            self.trace.append({"step": step, "mean_cost": round(mean_cost, 6), "weight": round(self.weight, 6)})
        return self.weight


def _text(completion) -> str:
    """A completion as GRPOTrainer passes it: a text, or (conversational rows) a list of messages."""
    if isinstance(completion, str):
        return completion
    return "".join(m.get("content") or "" for m in completion)


class ValidatorReward:
    """GRPOTrainer's reward function: the validator's score of every answer, minus the weighed cost.

    ``tasks``: problem id -> (StripsTask, target state). Every call scores one batch, then (with the
    Lagrangian) updates the cost weight from that batch's mean cost, averaged over all processes.
    """

    __name__ = "validator"  # TRL names the reward's logged metrics after it (rewards/validator/mean)

    def __init__(self, tasks: Mapping, weights: Weights, budget: int, dual: DualAscent, extract: str = "lenient"):
        self.tasks = tasks
        self.weights = weights
        self.budget = budget
        self.dual = dual
        self.extract = extract
        self.accelerator = None  # set once the trainer exists: the mean cost is taken over every process
        self.model = None  # the trainer's model, set with it: in eval mode during trainer.evaluate()
        self.scored = 0  # answers scored, and the seconds the validator took: its throughput
        self.seconds = 0.0
        self.calls = 0  # batches scored (the step when no trainer state is passed)

    def __call__(
        self, prompts, completions, completion_ids=None, problem_id=None, trainer_state=None, log_metric=None, **_
    ) -> list[float]:
        if problem_id is None:
            raise InputFileError("grpo: the dataset rows carry no problem_id (make_cot writes one per row)")
        t0 = time.perf_counter()
        scored = []
        for i, (completion, pid) in enumerate(zip(completions, problem_id, strict=True)):
            if pid not in self.tasks:
                raise InputFileError(f"grpo: problem {pid} of the sft dataset is not in sample_problems' problems")
            task, target = self.tasks[pid]
            tokens = len(completion_ids[i]) if completion_ids is not None else 0
            scored.append(score_answer(task, target, _text(completion), tokens, self.budget, self.extract))
        self.seconds += time.perf_counter() - t0
        self.scored += len(scored)
        weight = self.dual.weight  # this batch is weighed with the weight before its own update
        rewards = [s.reward(self.weights, weight) for s in scored]
        costs = [s.cost(self.weights) for s in scored]
        mean_cost = self._mean(costs)
        success = self._mean([s.success for s in scored])
        step = int(trainer_state.global_step) if trainer_state is not None else self.calls
        self.calls += 1
        if self.training():  # the evaluation's answers are scored too, but the dual follows training batches only
            self.dual.update(mean_cost, step)
        if log_metric is not None:  # into TRL's log history, beside reward and loss (success_first/last read it)
            log_metric("cost", mean_cost)
            log_metric("success", success)
            log_metric("cost_weight", weight)
        return rewards

    def training(self) -> bool:
        return self.model is None or bool(self.model.training)

    def _mean(self, values) -> float:
        values = [float(v) for v in values]
        acc = self.accelerator
        if acc is not None and acc.num_processes > 1:
            import torch

            t = acc.gather(torch.tensor(values, device=acc.device, dtype=torch.float32))
            return float(t.mean().item())
        return sum(values) / len(values) if values else 0.0

    def throughput(self) -> float | None:
        """Answers the validator scored per second (None before any)."""
        return round(self.scored / self.seconds, 1) if self.seconds > 0 else None


def problem_tasks(ctx, problem_ids) -> dict:
    """problem id -> (StripsTask, target) for the rows' problems, each task built once (sample_problems')."""
    from pipeline.problems import problem_task

    wanted = set(problem_ids)
    files = ctx.path(SampleProblems.pddl)
    tasks = {}
    for p in ctx.read(SampleProblems.problems):
        if p.id not in wanted:
            continue
        if not p.domain_file or not p.problem_file:
            raise InputFileError(
                f"sample_problems' problems.jsonl: problem {p.id} ({p.family}) is not a PDDL "
                "problem; grpo scores PDDL plans with the validator"
            )
        tasks[p.id] = (problem_task(p, files).strips, list(p.target))
    missing = sorted(wanted - set(tasks))
    if missing:
        raise InputFileError(
            f"sample_problems' problems.jsonl lacks problem(s) {', '.join(missing[:5])} of make_cot's "
            "sft dataset; rerun make_cot on this run's sample_problems (force=true)"
        )
    return tasks


def generation_batch(per_device: int, processes: int, accumulation: int, generations: int) -> int:
    """Completions per generation round: whole groups of ``generations`` and whole optimizer batches.

    TRL's default (per_device * processes * accumulation) must be divisible by num_generations; the
    least multiple of both keeps the presets' batch settings valid for any num_generations.
    """
    default = per_device * processes * accumulation
    return default * generations // math.gcd(default, generations)


def reward_trend(log_history: list[dict]) -> dict:
    """Mean reward (and success rate) of the sampled answers at the first and last logged training steps,
    and every logged step's reward (the metrics' reward curve)."""
    train = [e for e in log_history if "step" in e and "reward" in e]  # evaluation logs eval_reward
    success = [float(e["success"]) for e in train if "success" in e]
    # With the Lagrangian the reward's cost weight moves: the mean cost says whether the answers got cheaper.
    cost = [float(e["cost"]) for e in train if "cost" in e]
    return {
        "reward_first": float(train[0]["reward"]) if train else None,
        "reward_last": float(train[-1]["reward"]) if train else None,
        "success_first": success[0] if success else None,
        "success_last": success[-1] if success else None,
        "cost_first": cost[0] if cost else None,
        "cost_last": cost[-1] if cost else None,
        "rewards": [{"step": int(e["step"]), "reward": float(e["reward"])} for e in train],
    }


# ---- the method's parts (its registry entry is pipeline.train.methods.GRPO) ------------------------------------


def to_prompts(ds):
    """sft rows -> prompt-only rows (system and user turns); problem_id and the rest ride along to the reward."""

    def split(row):
        msgs = row["messages"]
        if not msgs or msgs[-1]["role"] != "assistant":
            raise InputFileError(f"sft row {row.get('problem_id')}: the last message must be the assistant's answer")
        return {"prompt": msgs[:-1]}

    return ds.map(split, remove_columns=["messages"])


def prompt_length(tok):
    """Tokens of the prompt as the trainer renders it for generation (the answer's budget is checked apart)."""

    def length(row) -> list[int]:
        enc = tok.apply_chat_template(row["prompt"], tokenize=True, add_generation_prompt=True, return_dict=True)
        return [len(enc["input_ids"])]

    return length


def _within_budget(ds, tok, room: int, max_length: int):
    """Drop prompts that leave less than max_completion_length tokens under train.max_length (a warning)."""
    measure = prompt_length(tok)
    keep = [i for i, row in enumerate(ds) if measure(row)[0] <= room]
    if len(keep) < len(ds):
        log.warning(
            "grpo: %d of %d prompts leave fewer than train.grpo.max_completion_length tokens under "
            "train.max_length=%d and are dropped; raise train.max_length or lower max_completion_length",
            len(ds) - len(keep),
            len(ds),
            max_length,
        )
    return ds.select(keep) if len(keep) < len(ds) else ds


def own_schedule(args: dict, block, train) -> dict:
    """The shared TrainingArguments with grpo's own learning rate, batch and length, where its block sets them.

    RL from the sft model wants a much smaller step than sft itself (the quickstart's tiny model: sft at 3e-3,
    GRPO collapses at 5e-4), more answers per update than sft's rows (a GRPO gradient from 4 prompts is mostly
    noise) and a hundred-odd steps rather than sft's epochs over every prompt. A train.max_steps >= 1 (a
    command line's quick run) still wins over train.grpo.max_steps.
    """
    if block.per_device_batch_size is not None:
        args["per_device_train_batch_size"] = block.per_device_batch_size
    if block.learning_rate is not None:
        args["learning_rate"] = block.learning_rate
    if block.max_steps is not None and train.max_steps < 1:
        args["max_steps"] = block.max_steps
    return args


def check(cfg) -> list[str]:
    """train.grpo.use_vllm needs vLLM importable here (TRL would fail deep in the trainer)."""
    import importlib.util

    if cfg.train.grpo.use_vllm and importlib.util.find_spec("vllm") is None:
        return [
            "train.grpo.use_vllm=true: vLLM is not installed here (pip install -e '.[vllm]', on a CUDA machine); "
            "or set train.grpo.use_vllm=false"
        ]
    return []


def make_trainer(p):
    """GRPOTrainer on the train split's prompts, the validator as its one reward function."""
    from accelerate import PartialState
    from trl import GRPOConfig, GRPOTrainer

    b, t = p.block, p.cfg.train
    if p.ctx is None:
        raise RuntimeError("grpo needs the stage context (TrainerParts.ctx) to read sample_problems")
    budget = b.max_completion_length
    room = int(t.max_length) - budget
    train = _within_budget(p.train, p.tokenizer, room, int(t.max_length))
    evals = _within_budget(p.eval, p.tokenizer, room, int(t.max_length)) if p.eval is not None else None
    if len(train) == 0:
        from pipeline.errors import StageFailed

        raise StageFailed(
            f"grpo: no train prompt fits train.max_length={t.max_length} with train.grpo.max_completion_length={budget}"
        )
    ids = list(train["problem_id"]) + (list(evals["problem_id"]) if evals is not None else [])
    dual = DualAscent(b.cost.weight, b.lagrangian.d, b.lagrangian.lr, b.lagrangian.enabled)
    reward = ValidatorReward(problem_tasks(p.ctx, ids), Weights.from_block(b), budget, dual, b.extract)
    args = own_schedule(dict(p.args), b, t)
    gens = b.num_generations
    # Whole groups per evaluation batch (TRL requires them), as many as the train batch holds: one group a
    # batch made the quickstart's end-of-training evaluation (200 prompts x 8 answers) take most of the stage.
    per_device = int(args["per_device_train_batch_size"])
    args["per_device_eval_batch_size"] = per_device * gens // math.gcd(per_device, gens)
    config = GRPOConfig(
        **args,
        num_generations=gens,
        max_completion_length=budget,
        temperature=b.temperature,
        beta=b.beta,
        generation_batch_size=generation_batch(
            per_device, PartialState().num_processes, t.gradient_accumulation_steps, gens
        ),
        remove_unused_columns=False,  # problem_id goes to the reward function
        use_vllm=b.use_vllm,
        vllm_mode=b.vllm_mode,
    )
    trainer = GRPOTrainer(
        model=p.model,
        reward_funcs=[reward],
        args=config,
        train_dataset=train,
        eval_dataset=evals,
        processing_class=p.tokenizer,
        peft_config=p.peft,
        callbacks=p.callbacks,
    )
    reward.accelerator, reward.model = trainer.accelerator, trainer.model
    return trainer


def metrics(trainer) -> dict:
    """What metrics.json adds for grpo: the reward trend, the validator's throughput, the Lagrangian's trace."""
    reward = next(f for f in trainer.reward_funcs if isinstance(f, ValidatorReward))
    out = reward_trend(trainer.state.log_history)
    out["validator"] = {
        "answers_scored": reward.scored,
        "seconds": round(reward.seconds, 4),
        "answers_per_second": reward.throughput(),
    }
    dual = reward.dual
    out["lagrangian"] = {
        "enabled": dual.enabled,
        "d": dual.d,
        "lr": dual.lr,
        "weight": dual.weight,
        "trace": dual.trace,
    }
    return out
