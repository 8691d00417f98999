"""Command line for SAM learning and domain quality.

    python -m pipeline.learn learn FAMILY [--demos N] [--seed S] [--sizes LO HI] [--demo-mode ff]
                                          [--demos-file demos.jsonl] [--save-demos FILE] [--out FILE]
    python -m pipeline.learn quality CANDIDATE REFERENCE [PROBLEM ...] [--family F --problems N --seed S
                                          --sizes LO HI] [--timeout S] [--mode ff] [--reference-mode M]
    python -m pipeline.learn eval FAMILY [--demos N] [--problems M] [--seed S] [...]

``learn`` prints (or writes) the learned domain: demonstrations come from
``--demos-file``, else the family's ``demos.jsonl``, else ``make_demos``.
``quality`` prints domain_quality's JSON for the given problem files or for
``--problems`` problems sampled from ``--family``. ``eval`` does both: learn
from N demos, score on M fresh problems (another seed). Exit 0 done, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pipeline.errors import PipelineError
from pipeline.solve import seconds


def _demos(args):
    from pipeline.learn.sam import family_demos, make_demos, read_demos

    if args.demos_file:
        return read_demos(args.demos_file)
    sizes = tuple(args.sizes) if args.sizes else None
    if args.fresh:
        return make_demos(args.family, args.demos, args.seed, sizes, args.demo_mode, args.timeout)
    return family_demos(args.family, args.demos, args.seed, sizes=sizes, mode=args.demo_mode, timeout=args.timeout)


def _learn(args) -> str:
    from pipeline.families import load_family
    from pipeline.learn.sam import Signature, learn_model, write_demos

    fam = load_family(args.family)
    demos = _demos(args)
    if args.save_demos:
        write_demos(args.save_demos, demos)
    model = learn_model(Signature.from_domain(fam.domain_file.read_text(encoding="utf-8"), str(fam.domain_file)), demos)
    print(
        f"learned {len(model.actions)} action(s) from {len(demos)} demo(s), "
        f"{sum(model.observed.values())} transition(s); regime: {'exact' if model.exact else 'positive'}",
        file=sys.stderr,
    )
    return model.to_pddl()


def _problems(args) -> list[str]:
    from pipeline.learn.sam import family_problems

    texts = [Path(p).read_text(encoding="utf-8") for p in getattr(args, "problem", []) or []]
    if args.family and args.problems:
        texts += family_problems(
            args.family, args.problems, args.problem_seed, tuple(args.sizes) if args.sizes else None
        )
    return texts


def whole(least: int):
    """An argparse type: a whole number, at least ``least`` (argparse turns the error into exit 2)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if value < least:
            raise argparse.ArgumentTypeError(f"expected a whole number >= {least}, got {text!r}")
        return value

    return parse


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m pipeline.learn", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)

    def common(p, family_required: bool):
        p.add_argument("--seed", type=int, default=0)
        p.add_argument("--sizes", type=int, nargs=2, metavar=("LO", "HI"))
        p.add_argument("--mode", default="ff", help="planner mode for the candidate (and reference) in quality")
        p.add_argument("--demo-mode", default="ff", help="planner mode that solves the demo problems (default ff)")
        p.add_argument("--timeout", type=seconds, default=10.0)
        if not family_required:
            p.add_argument("--family")

    def demo_options(p):  # learn and eval both learn from demonstrations first
        p.add_argument("family")
        common(p, True)
        p.add_argument("--demos", type=whole(1), default=40)
        p.add_argument("--demos-file")
        p.add_argument("--fresh", action="store_true", help="ignore the family's demos.jsonl")
        p.add_argument("--save-demos")
        p.add_argument("--out")

    demo_options(sub.add_parser("learn", help="learn a domain from demonstrations"))

    p = sub.add_parser("quality", help="score a candidate domain against a reference")
    p.add_argument("candidate")
    p.add_argument("reference")
    p.add_argument("problem", nargs="*")
    common(p, False)
    p.add_argument("--problems", type=whole(0), default=0, help="how many problems to sample from --family")
    p.add_argument("--problem-seed", type=int, default=1)
    p.add_argument("--reference-mode")

    p = sub.add_parser("eval", help="learn from a family's demos, then score on fresh problems")
    demo_options(p)
    p.add_argument("--problems", type=whole(1), default=100)
    p.add_argument("--problem-seed", type=int, default=1)
    p.add_argument("--reference-mode")

    args = ap.parse_args(argv)
    if args.sizes and not 1 <= args.sizes[0] <= args.sizes[1]:
        ap.error(f"--sizes {args.sizes[0]} {args.sizes[1]}: expected LO HI with 1 <= LO <= HI")
    try:
        if args.cmd in ("learn", "eval"):
            text = _learn(args)
            if args.out:
                Path(args.out).write_text(text, encoding="utf-8")
            if args.cmd == "learn":
                if not args.out:
                    print(text, end="")
                return 0
            from pipeline.families import load_family

            reference = load_family(args.family).domain_file.read_text(encoding="utf-8")
            candidate = text
        else:
            candidate = Path(args.candidate).read_text(encoding="utf-8")
            reference = Path(args.reference).read_text(encoding="utf-8")
        from pipeline.learn.quality import domain_quality

        problems = _problems(args)
        if not problems:
            raise PipelineError("no problems: give problem files, or --family F --problems N")
        q = domain_quality(candidate, reference, problems, args.timeout, args.mode, reference_mode=args.reference_mode)
        print(json.dumps(q, indent=2))
        return 0
    except (PipelineError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


def entry() -> None:
    """The console script (plan2evolve-learn)."""
    sys.exit(main())


if __name__ == "__main__":
    entry()
