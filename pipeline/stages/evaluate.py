"""evaluate: each model row plans the held-out problems; the validator scores every answer.

The evaluation set is the ``eval`` split of the seen families plus every
problem of the unseen families (``sample_problems``), at most ``eval.limit``
per family. Prompts are the paper's B.2.3 system and user prompts
(``prompt_cot`` adds one instruction); the answer is the last
``<FINAL>...</FINAL>`` block, read by the lenient plan parser and scored by
the validator (success, goal fraction, progress score, first invalid step).

Rows are ``eval.models`` x ``eval.baselines`` (see :mod:`pipeline.evaluation.rows`);
the planner row answers with the symbolic planner. Answers are stored per
(row, problem) in ``work.jsonl`` after each chunk, so an interrupted run
resumes. Outputs: ``results.jsonl`` (one record per answer) and
``summary.json`` (per row: overall, per family, per bin, seen vs unseen).
"""

from __future__ import annotations

import gc
import logging
import re
from dataclasses import replace

from omegaconf import DictConfig

from pipeline.cot.prompt import evaluation_chat, problem_prompt
from pipeline.errors import ConfigError, LLMError, StageFailed
from pipeline.evaluation.rows import TRAINED, Row, model_llm_config, resolve_rows
from pipeline.evaluation.scoring import majority, score
from pipeline.evaluation.summary import summarize
from pipeline.io import atomic_write_json, atomic_write_jsonl, content_hash, read_jsonl
from pipeline.pddl.plan_text import format_plan
from pipeline.planners import MODES, solve
from pipeline.progress import progress_bar
from pipeline.stages import Stage, register
from pipeline.stages.solve import problem_task

log = logging.getLogger("pipeline.evaluate")

BASELINES = ("plain", "prompt_cot", "majority", "pass_k")


def _bin_start(label: str) -> float:
    m = re.match(r"(\d+)", label)
    return float(m.group(1)) if m else float("inf")


def row_label(row: Row, baseline: str, k: int) -> str:
    if row.kind == "planner" or baseline == "plain":
        return row.name
    suffix = {
        "prompt_cot": "prompt_cot",
        "majority": f"majority@{k}",
        "pass_k": f"pass@{k}",
    }[baseline]
    return f"{row.name}+{suffix}"


def answer_key(ctx, row: Row, baseline: str, problem: dict, params: dict) -> str:
    """The store key of one row's answers to one problem.

    The row's name and source are part of it, not only its fingerprint: ``base`` (the tiny
    base model) and ``sft`` share the sft manifest's hash, and must not share answers.
    """
    return ctx.key("evaluate", row.name, row.kind, row.source, row.fingerprint, baseline, content_hash(problem), params)


@register
class Evaluate(Stage):
    name = "evaluate"
    requires = ("sample_problems",)
    config_keys = ("eval", "model", "llm", "planner")
    records_file = "work.jsonl"  # answers per (row, problem); results.jsonl is the output
    rejected_file = None

    def upstream(self, cfg: DictConfig) -> tuple[str, ...]:
        # Trained models are inputs too: a retrained sft must make a finished evaluation out of date.
        models = [str(m) for m in cfg.eval.models]
        trained = [m for m in TRAINED if m in models]
        if "base" in models and not cfg.model.path and "sft" not in trained:
            trained.append("sft")  # the tiny base model lives in the sft stage's folder
        return (*self.requires, *trained)

    def validate_config(self, cfg: DictConfig) -> list[str]:
        e = cfg.get("eval")
        if e is None:
            return ["eval: missing (conf/eval/default.yaml)"]
        problems = []
        if not e.models:
            problems.append("eval.models: name at least one model row")
        for b in e.baselines:
            if b not in BASELINES:
                problems.append(f"eval.baselines: unknown '{b}'; choose from {', '.join(BASELINES)}")
        if not isinstance(e.k, int) or e.k < 1:
            problems.append(f"eval.k={e.k!r}: a whole number >= 1")
        if not isinstance(e.max_new_tokens, int) or e.max_new_tokens < 1:
            problems.append(f"eval.max_new_tokens={e.max_new_tokens!r}: a whole number >= 1")
        if e.backend not in ("transformers", "vllm"):
            problems.append(f"eval.backend={e.backend!r}: transformers | vllm")
        if e.planner_mode not in MODES:
            problems.append(f"eval.planner_mode={e.planner_mode!r}: choose from {', '.join(MODES)}")
        if e.limit is not None and (not isinstance(e.limit, int) or e.limit < 1):
            problems.append(f"eval.limit={e.limit!r}: null or a whole number >= 1")
        return problems

    def _problems(self, ctx) -> list[dict]:
        limit = ctx.cfg.eval.limit
        out, per_family = [], {}
        for p in read_jsonl(ctx.upstream_dir("sample_problems") / "problems.jsonl"):
            if p["family_split"] == "seen" and p["split"] != "eval":
                continue
            n = per_family.get(p["family"], 0)
            if limit is not None and n >= limit:
                continue
            per_family[p["family"]] = n + 1
            out.append(p)
        return out

    def run(self, ctx) -> dict:
        e = ctx.cfg.eval
        self._transient: dict[str, dict] = {}
        rows = resolve_rows(ctx.cfg, ctx.run_dir)
        problems = self._problems(ctx)
        if not problems:
            raise StageFailed("the evaluation set is empty: sample_problems kept no eval-split or unseen problem")
        stage_sample = str(ctx.run_dir / "sample_problems")
        tasks = {p["id"]: problem_task(p, stage_sample) for p in problems}
        chats = {p["id"]: evaluation_chat(problem_prompt(tasks[p["id"]].domain_text, tasks[p["id"]].strips))
                 for p in problems}  # fmt: skip
        plan_rows = [(row, b) for row in rows for b in (["planner"] if row.kind == "planner" else e.baselines)]
        labels = [row_label(row, b, int(e.k)) for row, b in plan_rows]
        if len(set(labels)) != len(labels):
            raise ConfigError(["eval.models x eval.baselines: two rows get the same label"])
        store = ctx.store
        # one list of keys per row, in problem order (answers are stored and read back by them)
        row_keys = []
        for row, baseline in plan_rows:
            params = self._params(ctx, baseline)
            row_keys.append([answer_key(ctx, row, baseline, p, params) for p in problems])
        with progress_bar(len(plan_rows) * len(problems), "evaluate") as bar:
            for (row, baseline), label, keys in zip(plan_rows, labels, row_keys):
                todo = [(k, p) for k, p in zip(keys, problems) if not store.has(k)]
                bar.advance(len(problems) - len(todo))
                if not todo:
                    continue
                log.info("evaluate %s: %d problems (%s)", label, len(todo), row.source)
                if row.kind == "planner":
                    for key, p in todo:
                        store.add(
                            key,
                            {"records": [self._planner_record(ctx, p, tasks[p["id"]])]},
                        )
                        bar.advance()
                    continue
                self._answer_row(ctx, row, baseline, todo, tasks, chats, store, bar)
        store.finalize([k for keys in row_keys for k in keys if store.has(k)])
        records = []
        for (row, baseline), label, keys in zip(plan_rows, labels, row_keys):
            for p, key in zip(problems, keys):
                for r in (store.get(key) if store.has(key) else self._transient[key])["records"]:
                    records.append({**self._base(p), "model": label, "model_kind": row.kind, "baseline": baseline,
                                    **r})  # fmt: skip
        families = {}
        for p in problems:
            families.setdefault(p["family"], p["family_split"])
        bins = sorted({p["length_bin"] for p in problems}, key=_bin_start)
        meta = [{"name": label, "kind": row.kind, "baseline": b, "source": row.source}
                for (row, b), label in zip(plan_rows, labels)]  # fmt: skip
        summary = summarize(records, meta, families, bins)
        atomic_write_jsonl(ctx.dir / "results.jsonl", records)
        atomic_write_json(ctx.dir / "summary.json", summary)
        for name, m in summary["models"].items():
            o = m["overall"]
            log.info("evaluate %s: success %.3f, progress %.3f, valid %.3f on %d problems, %.0f tokens/answer",
                     name, o["success_rate"], o["progress_score"], o["valid_rate"], o["n"], o["mean_tokens"])  # fmt: skip
        overall = {name: m["overall"] for name, m in summary["models"].items()}
        errors = sum(1 for r in records if r.get("finish_reason") == "error")
        if errors:
            log.warning("evaluate: %d answers failed to generate (scored as failures, not stored: rerun to retry)",
                        errors)  # fmt: skip
        counts = {"records": len(records), "problems": len(problems), "rows": len(labels), "generation_errors": errors}
        return {"models": overall, "counts": counts}

    # ---- answering ---------------------------------------------------------------------------
    def _params(self, ctx, baseline: str) -> dict:
        e = ctx.cfg.eval
        sampled = baseline in ("majority", "pass_k")
        return {"max_new_tokens": int(e.max_new_tokens), "k": int(e.k) if sampled else 1, "seed": int(e.seed),
                "backend": str(e.backend), "dtype": str(e.dtype),
                "temperature": float(e.sample_temperature) if sampled else 0.0,
                "instruction": e.prompt_cot_instruction if baseline == "prompt_cot" else None}  # fmt: skip

    @staticmethod
    def _base(p: dict) -> dict:
        return {"problem_id": p["id"], "family": p["family"], "family_split": p["family_split"],
                "length_bin": p["length_bin"], "optimal_length": p["optimal_length"]}  # fmt: skip

    def _planner_record(self, ctx, p: dict, task) -> dict:
        e = ctx.cfg.eval
        r = solve(
            task,
            str(e.planner_mode),
            float(e.planner_timeout),
            int(ctx.cfg.planner.memory_mb),
        )
        output = f"<FINAL>\n{format_plan(r.plan or [])}</FINAL>" if r.status.found else ""
        rec = {"sample": 0, "output": output, **score(task.strips, output), "tokens": 0, "prompt_tokens": 0,
               "finish_reason": r.status.value}  # fmt: skip
        if not r.status.found:
            rec["reason"] = f"planner: {r.status.value} {r.message}".strip()
        return rec

    def _answer_row(self, ctx, row: Row, baseline: str, todo, tasks, chats, store, bar) -> None:
        from pipeline.llm import SamplingParams, make_llm, sampling_params

        e = ctx.cfg.eval
        params = self._params(ctx, baseline)
        llm = make_llm(model_llm_config(row, ctx.cfg))
        # The run's llm rows keep their own top_p and stop strings; model folders sample plainly.
        base = sampling_params(ctx.cfg.llm) if row.kind in ("llm", "endpoint") else SamplingParams()
        sp = replace(base, max_new_tokens=params["max_new_tokens"], temperature=params["temperature"],
                     seed=params["seed"])  # fmt: skip
        k = params["k"]
        try:
            for i in range(0, len(todo), int(e.chunk)):
                part = todo[i : i + int(e.chunk)]
                batch = []
                for _, p in part:
                    chat = chats[p["id"]]
                    if params["instruction"]:
                        chat = [
                            chat[0],
                            {
                                "role": "user",
                                "content": f"{chat[1]['content']}\n\n{params['instruction']}",
                            },
                        ]
                    batch += [chat] * k
                gens = llm.generate(batch, sp)
                if all(g.finish_reason == "error" for g in gens):
                    raise LLMError(f"model row '{row.name}' ({row.source}): every request failed: {gens[0].error}")
                for j, (key, p) in enumerate(part):
                    samples = gens[j * k : (j + 1) * k]
                    records = self._records(tasks[p["id"]].strips, baseline, samples)
                    if any(g.finish_reason == "error" for g in samples):
                        # Kept for this run's results but not stored: a rerun asks again (rate limits, timeouts).
                        self._transient[key] = {"records": records}
                    else:
                        store.add(key, {"records": records})
                    bar.advance()
        finally:
            del llm
            gc.collect()

    @staticmethod
    def _records(task, baseline: str, samples) -> list[dict]:
        def rec(i, g, **extra):
            out = {"sample": i, "output": g.text, **score(task, g.text), "tokens": g.completion_tokens,
                   "prompt_tokens": g.prompt_tokens, "finish_reason": g.finish_reason, **extra}  # fmt: skip
            if g.finish_reason == "error":
                out["reason"] = f"generation failed: {g.error}"
            return out

        if baseline == "majority":
            i = majority([g.text for g in samples])
            # cost of the vote: every sample's tokens
            return [
                rec(
                    i,
                    samples[i],
                    tokens=sum(g.completion_tokens for g in samples),
                    votes=len(samples),
                )
            ]
        return [rec(i, g) for i, g in enumerate(samples)]
