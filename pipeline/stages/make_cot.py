"""make_cot: verified chain-of-thought records and the training datasets (SFT and preference pairs).

For every plan of ``solve`` (kinds in ``cot.plans``) of a seen family's
problem, one SFT record: the paper's evaluation prompt (B.2.3; its request
reworded on the train split when ``cot.paraphrase`` is set) and an assistant
answer in ``cot.style``, ending with the plan in ``<FINAL>`` tags. A record is
kept only when its final plan replays valid and reaches the goal under the
pipeline's validator and equals the ground truth, and (template) every
statement agrees with the simulator or (llm) the mechanical checks pass;
otherwise it goes to ``rejected.jsonl`` with the reason. Unseen families are
evaluation-only and get no records.

Preference pairs per problem: chosen is the verified answer for its optimal
(or best known) plan; rejected is drawn from ``cot.preference.mix``
(``corrupt``, ``longer``, ``short``, see :mod:`pipeline.cot.preference`), and is
checked worse by the validator.

Outputs: ``sft.jsonl``, ``preference.jsonl``, the same as ``datasets`` folders
``sft/`` and ``preference/`` (splits ``train`` and ``eval``), ``rejected.jsonl``,
``stats.json`` and a dataset card ``README.md``. Answers are cached per plan in
``work.jsonl`` (keyed by problem, plan, style settings and LLM), so a rerun or
an interrupted LLM run resumes.
"""

from __future__ import annotations

import gc
import logging
import random
import shutil
from collections import Counter
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from pipeline.cot import card, preference
from pipeline.cot.checks import check_reasoning
from pipeline.cot.llm_cot import alignment_chat, judge
from pipeline.cot.prompt import (
    evaluation_chat,
    problem_prompt,
    template_paraphrase,
    with_request,
)
from pipeline.cot.symbolic import symbolic_cot
from pipeline.cot.template import check_claims, template_cot
from pipeline.errors import PipelineError, StageFailed
from pipeline.families import load_family
from pipeline.io import (
    atomic_write_json,
    atomic_write_jsonl,
    atomic_write_text,
    content_hash,
    file_hash,
    read_jsonl,
)
from pipeline.pddl.plan_text import extract_final, parse_plan
from pipeline.pddl.validate import validate_actions, validate_steps
from pipeline.progress import progress_bar
from pipeline.stages import Stage, register
from pipeline.stages.solve import problem_task

log = logging.getLogger("pipeline.make_cot")

STYLES = ("template", "llm", "symbolic")
PARAPHRASE = ("none", "template", "llm")
PLAN_KINDS = ("optimal", "ff", "suboptimal")


def verify_answer(task, plan: list[str], answer: str) -> str | None:
    """Why an assistant answer cannot be kept (None when its final plan is the ground truth and succeeds)."""
    final = extract_final(answer)
    if final is None:
        return "no <FINAL> block"
    steps = parse_plan(final)
    verdict = validate_steps(task, steps)
    if not verdict.success:
        return f"final plan does not succeed: {verdict.reason}"
    if [s.text for s in steps] != plan:
        return "final plan differs from the ground truth"
    return None


class _Item:
    """One plan of one problem on its way to an SFT record."""

    def __init__(self, problem: dict, solution: dict, key: str):
        self.problem, self.solution, self.key = problem, solution, key
        self.plan: list[str] = solution["plan"]

    @property
    def rng(self) -> random.Random:
        return random.Random(self.key)


@register
class MakeCot(Stage):
    name = "make_cot"
    requires = ("solve",)
    config_keys = ("cot", "llm", "model")
    records_file = "work.jsonl"  # cache of answers per plan; sft.jsonl and preference.jsonl are the outputs
    rejected_file = None

    def validate_config(self, cfg: DictConfig) -> list[str]:
        c = cfg.get("cot")
        if c is None:
            return ["cot: missing (conf/cot/default.yaml)"]
        problems = []
        if c.style not in STYLES:
            problems.append(f"cot.style={c.style!r}: choose from {', '.join(STYLES)}")
        if c.paraphrase not in PARAPHRASE:
            problems.append(f"cot.paraphrase={c.paraphrase!r}: choose from {', '.join(PARAPHRASE)}")
        bad = [k for k in c.plans if k not in PLAN_KINDS]
        if bad or not c.plans:
            problems.append(f"cot.plans={list(c.plans)}: a non-empty list of {', '.join(PLAN_KINDS)}")
        mix = c.preference.mix
        if any(k not in preference.KINDS for k in mix) or any(float(w) < 0 for w in mix.values()):
            problems.append(f"cot.preference.mix: weights >= 0 for {', '.join(preference.KINDS)}")
        if not isinstance(c.preference.pairs_per_problem, int) or c.preference.pairs_per_problem < 0:
            problems.append("cot.preference.pairs_per_problem: a whole number >= 0")
        if not isinstance(c.template.alternatives, int) or c.template.alternatives < 0:
            problems.append("cot.template.alternatives: a whole number >= 0")
        if not 0 <= float(c.template.backtrack) <= 1:
            problems.append("cot.template.backtrack: a share between 0 and 1")
        return problems

    # ---- inputs -------------------------------------------------------------------------------
    def _items(self, ctx) -> tuple[list[_Item], Counter]:
        sample_dir = ctx.run_dir / "sample_problems"
        problems = {p["id"]: p for p in read_jsonl(sample_dir / "problems.jsonl")}
        cot_cfg = OmegaConf.to_container(ctx.cfg.cot, resolve=True)
        answer_cfg = self._answer_settings(ctx, cot_cfg)
        skipped: Counter = Counter()
        items, seen = [], set()
        for sol in read_jsonl(ctx.upstream_dir("solve") / "solutions.jsonl"):
            p = problems.get(sol["problem_id"])
            if p is None:
                raise PipelineError(f"solve's solution for {sol['problem_id']} has no problem in {sample_dir}; "
                                    "rerun solve (force=true)")  # fmt: skip
            if p["family_split"] == "unseen":
                skipped["unseen_family"] += 1
                continue
            if sol["kind"] not in cot_cfg["plans"]:
                skipped[f"kind_{sol['kind']}_not_in_cot.plans"] += 1
                continue
            plan_id = (p["id"], tuple(sol["plan"]))
            if plan_id in seen:  # the FF plan is often the optimal one
                skipped["same_plan_twice"] += 1
                continue
            seen.add(plan_id)
            key = ctx.key("make_cot", content_hash(p), sol["plan"], sol["kind"], answer_cfg)
            items.append(_Item(p, sol, key))
        return items, skipped

    def _answer_settings(self, ctx, cot_cfg: dict) -> dict:
        """What an answer depends on (its cache key): the style's settings, and for LLM answers the
        model, the prompts and the family descriptions; not the preference mix or the card's settings."""
        out = {"style": cot_cfg["style"], "paraphrase": cot_cfg["paraphrase"], "seed": cot_cfg["seed"]}
        if cot_cfg["style"] == "template":
            out["template"] = cot_cfg["template"]
        if self._uses_llm(ctx.cfg):
            from pipeline.prompts import PROMPTS_DIR

            out["llm"] = OmegaConf.to_container(ctx.cfg.llm, resolve=True)
            out["prompts"] = {n: file_hash(PROMPTS_DIR / f"{n}.j2") for n in ("cot_alignment", "paraphrase")}
            out["descriptions"] = {k: content_hash(v) for k, v in self._family_descriptions.items()}
        return out

    @staticmethod
    def _uses_llm(cfg: DictConfig) -> bool:
        return cfg.cot.style == "llm" or cfg.cot.paraphrase == "llm"

    def config_ignored(self, cfg: DictConfig) -> tuple[str, ...]:
        # With template or symbolic answers (and no LLM paraphrase) the llm config changes nothing here.
        return () if self._uses_llm(cfg) else ("llm",)

    # ---- answers --------------------------------------------------------------------------------
    def _chat(self, ctx, item: _Item, task, paraphrases: dict) -> list[dict]:
        chat = evaluation_chat(problem_prompt(task.domain_text, task.strips))
        if item.problem["split"] != "train":
            return chat  # evaluation prompts stay exactly the paper's
        mode = ctx.cfg.cot.paraphrase
        if mode == "template":
            return template_paraphrase(chat, random.Random(item.key + "paraphrase"))
        if mode == "llm" and item.key in paraphrases:
            return with_request(chat, paraphrases[item.key])
        return chat

    def _answer(self, ctx, item: _Item, task, llm_text: str | None) -> tuple[str | None, str | None]:
        style, plan = ctx.cfg.cot.style, item.plan
        if style == "template":
            t = ctx.cfg.cot.template
            cot = template_cot(task.strips, plan, item.rng, optimal=item.solution["kind"] == "optimal",
                               alternatives=int(t.alternatives), backtrack=float(t.backtrack))  # fmt: skip
            problems = check_claims(task.strips, plan, cot.claims) + check_reasoning(task.strips, plan, cot.text)
            return (None, "template claims contradict the simulator: " + problems[0]) if problems else (cot.text, None)
        if style == "symbolic":
            return symbolic_cot(plan, item.solution["states"]), None
        return judge(task.strips, plan, llm_text or "")

    def _generate(self, ctx, chats: list[list[dict]], seed_offset: int = 0) -> list:
        from dataclasses import replace

        from pipeline.llm import make_llm, sampling_params

        if not hasattr(self, "_llm"):
            self._llm = make_llm(ctx.cfg.llm)
        params = sampling_params(ctx.cfg.llm)
        return self._llm.generate(chats, replace(params, seed=params.seed + seed_offset))

    def _paraphrases(self, ctx, todo: list[tuple[_Item, object]]) -> dict:
        """LLM rewordings of the request paragraph for train-split items (cot.paraphrase=llm)."""
        from pipeline.cot.prompt import REQUEST
        from pipeline.prompts import render_chat

        wanted = [it for it, _ in todo if it.problem["split"] == "train"]
        out = {}
        chunk = int(ctx.cfg.cot.llm.chunk)
        for i in range(0, len(wanted), chunk):
            part = wanted[i : i + chunk]
            # The same chat for every item: the k-th copy in a call is sampled with seed + k, and each
            # call starts where the last one ended (by the item's hash), so rewordings do not repeat.
            offset = int(part[0].key[:8], 16)
            gens = self._generate(ctx, [render_chat("paraphrase", request=REQUEST) for _ in part], offset)
            for it, g in zip(part, gens):
                text = g.text.strip().strip('"')
                if g.finish_reason == "stop" and 20 <= len(text) <= 4 * len(REQUEST) and "<" not in text:
                    out[it.key] = text
        return out

    def run(self, ctx) -> dict:
        c = ctx.cfg.cot
        self._llm_failures = 0
        # read once: the LLM prompts and the answer keys both use them
        self._family_descriptions = self._descriptions(ctx) if self._uses_llm(ctx.cfg) else {}
        items, skipped = self._items(ctx)
        store = ctx.store
        todo = [it for it in items if not store.has(it.key)]
        stage_sample = str(ctx.run_dir / "sample_problems")
        tasks: dict[str, object] = {}

        def task_of(problem):
            if problem["id"] not in tasks:
                tasks[problem["id"]] = problem_task(problem, stage_sample)
            return tasks[problem["id"]]

        with progress_bar(len(items), f"make_cot ({c.style})") as bar:
            bar.advance(len(items) - len(todo))
            chunk = int(c.llm.chunk) if self._uses_llm(ctx.cfg) else max(len(todo), 1)
            for i in range(0, len(todo), chunk):
                part = [(it, task_of(it.problem)) for it in todo[i : i + chunk]]
                paraphrases = self._paraphrases(ctx, part) if c.paraphrase == "llm" else {}
                llm_texts: list[str | None] = [None] * len(part)
                if c.style == "llm":
                    chats = [alignment_chat(self._family_descriptions.get(it.problem["family"], ""),
                                            problem_prompt(t.domain_text, t.strips), it.plan) for it, t in part]  # fmt: skip
                    llm_texts = []
                    for g in self._generate(ctx, chats):
                        llm_texts.append(g.text if g.finish_reason != "error" else None)
                for (it, task), text in zip(part, llm_texts):
                    if c.style == "llm" and text is None:
                        # Not stored: a failed call (rate limit, timeout) is retried when the stage is rerun.
                        self._llm_failures += 1
                        bar.advance()
                        continue
                    verdict = validate_actions(task.strips, it.plan)
                    if not verdict.success:
                        answer, reason = None, f"solve's plan does not succeed: {verdict.reason}"
                    else:
                        answer, reason = self._answer(ctx, it, task, text)
                    if answer is not None:
                        reason = verify_answer(task.strips, it.plan, answer)
                    store.add(it.key, {"messages": None if reason else
                                       [*self._chat(ctx, it, task, paraphrases),
                                        {"role": "assistant", "content": answer}],
                                       "reason": reason})  # fmt: skip
                    bar.advance()
        store.finalize([it.key for it in items if store.has(it.key)])
        if hasattr(self, "_llm"):  # free the model (GPU memory) before later stages run in this process
            del self._llm
            gc.collect()
        return self._write(ctx, items, skipped, task_of)

    def _descriptions(self, ctx) -> dict[str, str]:
        out = {}
        for ref in ctx.cfg.families:
            fam = load_family(str(ref), require_domain=False)
            out[fam.name] = fam.description_file.read_text(encoding="utf-8")
        return out

    # ---- outputs --------------------------------------------------------------------------------
    def _write(self, ctx, items: list[_Item], skipped: Counter, task_of) -> dict:
        c = ctx.cfg.cot
        sft, rejected = [], []
        by_problem: dict[str, list[dict]] = {}
        for it in items:
            if not ctx.store.has(it.key):
                rejected.append({"problem_id": it.problem["id"], "family": it.problem["family"],
                                 "split": it.problem["split"], "plan": it.plan,
                                 "reason": "LLM call failed (see the log); rerun the stage to retry"})  # fmt: skip
                continue
            work = ctx.store.get(it.key)
            base = {"problem_id": it.problem["id"], "family": it.problem["family"], "split": it.problem["split"],
                    "length_bin": it.problem["length_bin"], "style": c.style, "plan_kind": it.solution["kind"]}  # fmt: skip
            if work["reason"]:
                rejected.append({**base, "plan": it.plan, "reason": work["reason"]})
                continue
            rec = {**base, "optimal_length": it.problem["optimal_length"], "plan": it.plan,
                   "length": len(it.plan), "verified": True, "messages": work["messages"]}  # fmt: skip
            sft.append(rec)
            by_problem.setdefault(it.problem["id"], []).append(rec)
        problem_of = {it.problem["id"]: it.problem for it in items}
        pairs = self._pairs(ctx, by_problem, problem_of, task_of, rejected)
        atomic_write_jsonl(ctx.dir / "sft.jsonl", sft)
        atomic_write_jsonl(ctx.dir / "preference.jsonl", pairs)
        atomic_write_jsonl(ctx.dir / "rejected.jsonl", rejected)
        _save_datasets(ctx.dir, sft, pairs)
        tokenizer = c.tokenizer or ctx.cfg.model.path
        st = card.stats(sft, pairs, tokenizer)
        st["rejected"] = dict(Counter(r["reason"].split(":")[0] for r in rejected))
        st["skipped"] = dict(skipped)
        atomic_write_json(ctx.dir / "stats.json", st)
        atomic_write_text(
            ctx.dir / "README.md",
            card.card_text(ctx.cfg.run, st, sft, pairs, int(c.card_samples)),
        )
        if items and not sft:
            raise StageFailed(f"make_cot kept no record; see {ctx.dir / 'rejected.jsonl'}")
        log.info("make_cot: %d SFT records, %d preference pairs, %d rejected; card %s",
                 len(sft), len(pairs), len(rejected), ctx.dir / "README.md")  # fmt: skip
        return {
            "stats": st,
            "counts": {
                "records": len(sft),
                "llm_failures": self._llm_failures,
                "preference_pairs": len(pairs),
                "rejected": len(rejected),
                **{f"sft_{k}": v for k, v in st["counts"]["sft"].items()},
            },
        }

    def _pairs(self, ctx, by_problem: dict[str, list[dict]], problem_of: dict[str, dict], task_of,
               rejected: list[dict]) -> list[dict]:  # fmt: skip
        pc = ctx.cfg.cot.preference
        weights = {k: float(w) for k, w in pc.mix.items() if float(w) > 0}
        pairs = []
        for pid, recs in by_problem.items():
            chosen = next((r for r in recs if r["plan_kind"] == "optimal"), None)
            if chosen is None:  # best known plan when no optimal one was proved
                chosen = min(recs, key=lambda r: r["length"])
            task = task_of(problem_of[pid]).strips
            rng = random.Random(content_hash([pid, chosen["plan"], int(ctx.cfg.cot.seed)]))
            answer = chosen["messages"][-1]["content"]
            options = dict(weights)
            made = 0
            while options and made < int(pc.pairs_per_problem):
                kind = rng.choices(list(options), weights=list(options.values()))[0]
                options.pop(kind)
                if kind == "longer":
                    longer = [r for r in recs if r["length"] > chosen["length"]]
                    out = (
                        (
                            longer[0]["messages"][-1]["content"],
                            {"length": longer[0]["length"]},
                        )
                        if longer
                        else None
                    )
                else:
                    out = getattr(preference, kind)(task, chosen["plan"], answer, rng)
                if out is None:
                    continue
                bad_answer, detail = out
                if not preference.is_worse(task, kind, bad_answer, chosen["length"]):
                    rejected.append({"problem_id": pid, "family": chosen["family"], "split": chosen["split"],
                                     "kind": f"preference_{kind}",
                                     "reason": f"rejected answer ({kind}) is not worse by the validator"})  # fmt: skip
                    continue
                pairs.append({
                    "problem_id": pid, "family": chosen["family"], "split": chosen["split"],
                    "length_bin": chosen["length_bin"], "style": chosen["style"], "rejected_kind": kind,
                    "detail": detail, "prompt": chosen["messages"][:-1],
                    "chosen": [chosen["messages"][-1]], "rejected": [{"role": "assistant", "content": bad_answer}],
                })  # fmt: skip
                made += 1
        return pairs


def _features(kind: str):
    from datasets import Features, Value

    msg = [{"role": Value("string"), "content": Value("string")}]
    common = {"problem_id": Value("string"), "family": Value("string"), "length_bin": Value("string"),
              "style": Value("string")}  # fmt: skip
    if kind == "sft":
        return Features({"messages": msg, **common, "plan_kind": Value("string")})
    return Features(
        {
            "prompt": msg,
            "chosen": msg,
            "rejected": msg,
            **common,
            "rejected_kind": Value("string"),
        }
    )


def _save_datasets(stage_dir: Path, sft: list[dict], pairs: list[dict]) -> None:
    """``sft/`` and ``preference/`` as datasets folders (train and eval splits), replaced atomically."""
    try:
        import datasets
        from datasets import Dataset, DatasetDict
    except ImportError:
        raise PipelineError("make_cot writes `datasets` folders: install the train extra "
                            "(pip install torch==2.13.0 -e \".[train]\")") from None  # fmt: skip
    datasets.disable_progress_bars()  # the stage has its own progress line
    for name, rows in (("sft", sft), ("preference", pairs)):
        features = _features(name)
        splits = {}
        for split in ("train", "eval"):
            chosen = [r for r in rows if r["split"] == split]
            # from_dict with explicit features: an empty split still has its columns
            splits[split] = Dataset.from_dict({k: [r[k] for r in chosen] for k in features}, features=features)
        tmp = stage_dir / f".{name}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        # one shard per split: datasets writes an empty split as 0 shards, which load_from_disk cannot read
        DatasetDict(splits).save_to_disk(str(tmp), num_shards={split: 1 for split in splits})
        final = stage_dir / name
        shutil.rmtree(final, ignore_errors=True)
        tmp.rename(final)
