"""Where a trained grid model goes wrong, one step at a time: the first wrong line of its answer to each held-out step.

    OMP_NUM_THREADS=1 python benchmarks/r2c_step_errors.py outputs/r2c_quickstart [--model sft/model] [--json PATH]

Closed-loop success mixes every step's errors with where they lead. This takes the oracle's own
episodes on the run's held-out ``grid_room`` problems (solve's solutions of the eval split), asks
the model each step's prompt (teacher-forced states: the oracle's, not the model's), decodes
greedily and compares the answer with the oracle's CoT-D line by line. It prints how often the move
is the oracle's (a lower bound on a good move: another shortest move is as good), and which line is
the first wrong one (``at``: the extraction; ``near``/``explore``: the prediction; ``up``/``down``/
``left``/``right``: the selection analysis; ``next``: the move alone), split by whether the move was
still the oracle's. The run's own grid settings are read from its make_cot manifest.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import Counter
from pathlib import Path


def steps_of(run: Path, family: str) -> list[tuple]:
    """(step index, Turn, oracle move) of every step of the oracle's held-out episodes of ``family``."""
    from pipeline.kinds.grid.state import Turn

    out = []
    for line in (run / "solve" / "solutions.jsonl").read_text().splitlines():
        s = json.loads(line)
        if s["split"] == "eval" and s["family"] == family:
            out += [(i, Turn.from_data(st["turn"]), tuple(st["move"])) for i, st in enumerate(s["data"]["steps"])]
    return out


def first_wrong(answer: str, reference: str) -> str | None:
    """The first word of the first reference line the answer does not match (None: the answer is the reference)."""
    from pipeline.kinds.grid.cotd import first_wrong_line

    return first_wrong_line(answer, reference)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("run", type=Path, help="a grid run folder (outputs/<run>) with solve and a trained model")
    ap.add_argument("--model", default="sft/model", help="the model folder, relative to the run (sft/model)")
    ap.add_argument("--family", default="grid_room")
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--json", type=Path, help="also write the counts to this file")
    args = ap.parse_args(argv)
    needed = [args.run / "make_cot" / "manifest.json", args.run / "solve" / "solutions.jsonl", args.run / args.model]
    missing = [str(p) for p in needed if not p.exists()]
    if missing:
        print(
            f"r2c_step_errors: {args.run} is not a grid run with make_cot, solve and {args.model}: missing "
            f"{', '.join(missing)}",
            file=sys.stderr,
        )
        return 2

    from pipeline.kinds.grid.cotd import cotd_answer, parts_of, prompt
    from pipeline.kinds.groups import group_config

    params = json.loads((args.run / "make_cot" / "manifest.json").read_text()).get("config", {})
    # The run's grid settings as make_cot hashed them, over conf/grid's defaults (an older run may lack a key).
    grid, style = group_config("grid", params.get("grid") or {}), (params.get("cot") or {}).get("style", "template")
    rules, parts, unexplored = grid.rules, parts_of(style, grid), grid.unexplored
    items = [
        (i, prompt(t, rules, "compact", parts=parts, unexplored=unexplored), cotd_answer(t, m, "compact", parts=parts))
        for i, t, m in steps_of(args.run, args.family)
    ]
    if not items:
        print(f"no held-out {args.family} steps in {args.run}/solve", file=sys.stderr)
        return 2
    from pipeline.llm import SamplingParams
    from pipeline.llm.transformers_backend import TransformersBackend

    # evaluate's own backend for a local model folder: left-padded batches, greedy at temperature 0
    llm = TransformersBackend(str(args.run / args.model), device="cpu", dtype="auto", batch_size=args.batch)
    gens = llm.generate([m for _, m, _ in items], SamplingParams(temperature=0.0, max_new_tokens=128))
    moves_right, first = 0, Counter()
    for (_, _, ref), gen in zip(items, gens, strict=False):
        right = gen.text.strip().split("\n")[-1].strip() == ref.split("\n")[-1]
        moves_right += right
        wrong = first_wrong(gen.text, ref)
        if wrong is not None:
            first[(wrong, right)] += 1
    n = len(items)
    print(
        f"{args.run} ({args.model}, parts {', '.join(parts) or 'none'}): {n} held-out steps, the oracle's move "
        f"{moves_right / n:.3f}"
    )
    print("| first wrong line | move still the oracle's | move wrong |\n| --- | ---: | ---: |")
    for line in sorted({w for w, _ in first}, key=lambda w: -(first[(w, True)] + first[(w, False)])):
        print(f"| {line} | {first[(line, True)]} | {first[(line, False)]} |")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(
            json.dumps(
                {
                    "run": str(args.run),
                    "steps": n,
                    "oracle_move": moves_right / n,
                    "first_wrong": [{"line": w, "move_right": r, "count": c} for (w, r), c in first.most_common()],
                },
                indent=2,
            )
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
