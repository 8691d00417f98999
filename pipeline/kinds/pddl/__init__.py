"""The PDDL task kind: the paper's families and any user domain folder.

Sampling and solving live in :mod:`pipeline.kinds.pddl.sample` and
:mod:`pipeline.kinds.pddl.solve`; chains of thought and preference pairs in
:mod:`pipeline.kinds.pddl.cot`; the one-turn episode and the planner's answer
in :mod:`pipeline.kinds.pddl.episode`.
"""

from __future__ import annotations

from pipeline.kinds import Answer, Pairs, RowAnswer, TaskKind, register_kind


@register_kind
class PddlKind(TaskKind):
    name = "pddl"

    def sample(self, ctx, family):
        from pipeline.kinds.pddl.sample import sample_family

        return sample_family(ctx, family)

    def solve(self, problem, files, settings):
        from pipeline.kinds.pddl.solve import solve_problem

        return solve_problem(problem, files, settings)

    def prompt(self, problem, files, fmt="paper"):
        from pipeline.kinds.pddl.cot import prompt

        return prompt(problem, files, fmt)

    def cot_answer(self, problem, files, solution, style, settings, rng):
        from pipeline.kinds.pddl.cot import cot_answer

        return Answer(*cot_answer(problem, files, solution, style, settings, rng))

    def cot_request(self, problem, files, solution, description):
        from pipeline.kinds.pddl.cot import cot_request

        return cot_request(problem, files, solution, description)

    def cot_judge(self, problem, files, solution, text):
        from pipeline.kinds.pddl.cot import cot_judge

        return Answer(*cot_judge(problem, files, solution, text))

    def preference_pairs(self, problem, files, records, settings):
        from pipeline.kinds.pddl.cot import preference_pairs

        return Pairs(*preference_pairs(problem, files, records, settings))

    def episode(self, problem, files, settings):
        from pipeline.kinds.pddl.episode import PddlEpisode

        # evaluate passes eval.extract as params["extract"]; rows made before the key existed read leniently.
        # params["progress"] only when eval.progress is not the target reading (older keys stay valid).
        return PddlEpisode(
            problem,
            files,
            str(settings.get("extract", "lenient")),
            str(settings.get("format", "paper")),
            str(settings.get("progress", "target")),
        )

    def oracle_answer(self, problem, files, settings, messages):
        from pipeline.kinds.pddl.episode import planner_answer

        return RowAnswer(*planner_answer(problem, files, settings))

    def check_family(self, family):
        from pipeline.errors import PipelineError
        from pipeline.families import generator_problems
        from pipeline.pddl import load_task

        if family.generator:  # else the generic sampler draws (random walks from the examples)
            problems = generator_problems(family, family.generator)
            if problems:
                return problems
        try:
            for example in family.example_problems:
                load_task(family.domain_file, example)
        except PipelineError as exc:
            return [str(exc)]
        return generator_args_problems(family)

    def required_files(self, family):
        missing = []
        if not family.domain_file.exists():
            missing.append("domain.pddl (the reference domain)")
        if not family.description_file.exists():
            missing.append("description.md (what the objects, actions and goals are)")
        if not family.example_problems and not family.generator:
            missing.append("problems/*.pddl (at least one example problem, since family.yaml names no generator)")
        return missing


def generator_args_problems(family) -> list[str]:
    """What is wrong with family.yaml's ``generator_args``, as its generator's module says (``check_args``)."""
    import inspect

    from pipeline.families import load_generator

    if not family.generator_args:
        return []
    where = f"{family.path / 'family.yaml'}"
    if not isinstance(family.generator_args, dict):
        return [f"{where}: generator_args: expected a mapping of the generator's settings"]
    # the module of the generator family.yaml names, loaded as sampling loads it (check_family loaded it first)
    module = inspect.getmodule(load_generator(family.generator, where)) if family.generator else None
    check = getattr(module, "check_args", None)
    if check is None:
        return [f"{where}: generator_args: the generator {family.generator or '(generic walks)'} takes none"]
    return [f"{where}: {p}" for p in check(family.generator_args)]
