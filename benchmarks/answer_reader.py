"""The answer reader against a public benchmark's own verdicts: PlanBench's raw PDDL-format LLM answers.

    python benchmarks/answer_reader.py DIR [--json OUT] [--show N]

DIR is a checkout of PlanBench (github.com/karthikv792/LLMs-Planning) or its
``llm_planning_analysis`` folder. The script reads every
``results/{blocksworld,logistics}/<model>/task_1_*pddl.json`` there (GPT-4's
one-shot and zero-shot answers, Llama-3.1-405B's and o1-preview's zero-shot
ones: 1,800 answers at the repository's head), each answer's
``llm_raw_response`` and PlanBench's verdict of it (``llm_correct``, or
``correct`` in the older files; PlanBench extracts the plan and runs VAL on it).
PlanBench's prompts ask for the plan in PDDL, not in a ``<FINAL>`` block, so
each raw answer is wrapped in one, ``<FINAL>\\n{answer}\\n</FINAL>``, and scored
as ``python -m pipeline.validate DOMAIN PROBLEM --answers`` scores it
(``pipeline.validate.answer_verdict``) with both readers (``--extract lenient``
and ``strict``), on PlanBench's own domain and instance files
(``instances/<domain>/generated_domain.pddl``,
``instances/<domain>/generated_basic/instance-<id>.pddl``).

It prints, per results file and reader, how many of our verdicts (valid and
reaching the goal) agree with PlanBench's, the totals, and the first ``--show``
disagreements of the lenient reader with their reason.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path
from typing import NamedTuple

from pipeline.pddl import load_task
from pipeline.pddl.plan_text import EXTRACTORS
from pipeline.validate import answer_verdict

DOMAINS = ("blocksworld", "logistics")


class Case(NamedTuple):  # not a dataclass: the tests load this script by path, outside sys.modules
    source: str  # results file, relative to DIR: <domain>/<model>/<task>.json
    domain: str
    instance: int
    answer: str  # the raw response, wrapped in <FINAL>
    verdict: bool  # PlanBench's


def root_of(folder: Path) -> Path | None:
    """The folder holding results/ and instances/: DIR itself or its llm_planning_analysis/ (None: neither)."""
    for root in (folder, folder / "llm_planning_analysis"):
        if (root / "results").is_dir() and (root / "instances").is_dir():
            return root
    return None


def cases(root: Path) -> list[Case]:
    out = []
    for domain in DOMAINS:
        for path in sorted((root / "results" / domain).glob("*/task_1_*pddl.json")):
            for row in json.loads(path.read_text())["instances"]:
                verdict = row.get("llm_correct", row.get("correct"))
                if not row.get("llm_raw_response") or verdict is None:
                    continue  # not generated, or never scored: nothing to agree with
                answer = f"<FINAL>\n{row['llm_raw_response']}\n</FINAL>"
                out.append(Case(str(path.relative_to(root / "results")), domain, row["instance_id"], answer, verdict))
    return out


def score_all(root: Path, todo: list[Case]) -> list[dict[str, dict]]:
    """Each case's verdict by each reader; a (domain, instance) task is loaded once."""
    by_task: dict[tuple[str, int], list[int]] = {}
    for k, case in enumerate(todo):
        by_task.setdefault((case.domain, case.instance), []).append(k)
    verdicts: list[dict[str, dict]] = [{} for _ in todo]
    for (domain, instance), ks in by_task.items():
        folder = root / "instances" / domain
        task = load_task(folder / "generated_domain.pddl", folder / "generated_basic" / f"instance-{instance}.pddl")
        for k in ks:
            verdicts[k] = {mode: answer_verdict(task.strips, todo[k].answer, mode) for mode in EXTRACTORS}
    return verdicts


def table(todo: list[Case], verdicts: list[dict[str, dict]]) -> list[dict]:
    rows: dict[str, Counter] = {case.source: Counter() for case in todo} | {"total": Counter()}
    for case, v in zip(todo, verdicts, strict=True):
        for source in (case.source, "total"):
            c = rows[source]
            c["answers"] += 1
            c["planbench_valid"] += case.verdict
            for mode in EXTRACTORS:
                c[f"{mode}_agree"] += v[mode]["success"] == case.verdict
    return [{"results": name, **counts} for name, counts in rows.items()]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("dir", type=Path, help="a PlanBench checkout (karthikv792/LLMs-Planning)")
    p.add_argument("--json", type=Path, help="write the table and the disagreements here")
    p.add_argument("--show", type=int, default=5, help="print this many lenient disagreements")
    args = p.parse_args(argv)
    root = root_of(args.dir)
    todo = cases(root) if root is not None else []
    if not todo:
        where = f"{args.dir}: no results/ and instances/ here or in llm_planning_analysis/"
        if root is not None:
            where = f"{root / 'results'}: no task_1_*pddl.json answers under {', '.join(DOMAINS)}"
        print(f"error: {where} (expected a PlanBench checkout, github.com/karthikv792/LLMs-Planning)", file=sys.stderr)
        return 2
    verdicts = score_all(root, todo)
    rows = table(todo, verdicts)
    width = max(len(r["results"]) for r in rows)
    heads = " ".join(f"{m + ' agree':>15}" for m in EXTRACTORS)
    print(f"{'results (PlanBench, <FINAL>-wrapped)':<{width}} {'answers':>7} {'PB valid':>8} {heads}")
    for r in rows:
        n = r["answers"]
        agree = " ".join(f"{r[f'{m}_agree']:>6} ({r[f'{m}_agree'] / n:6.1%})" for m in EXTRACTORS)
        print(f"{r['results']:<{width}} {n:>7} {r['planbench_valid']:>8} {agree}")
    differ = [
        {"results": c.source, "instance": c.instance, "planbench": c.verdict, "reason": v["lenient"]["reason"]}
        for c, v in zip(todo, verdicts, strict=True)
        if v["lenient"]["success"] != c.verdict
    ]
    for d in differ[: args.show]:
        print(f"lenient differs: {d['results']} instance {d['instance']} (PlanBench: {d['planbench']}): {d['reason']}")
    if args.json:
        args.json.write_text(json.dumps({"table": rows, "lenient_disagreements": differ}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
