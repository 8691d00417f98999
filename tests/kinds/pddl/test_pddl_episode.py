"""The PDDL episode: the planner row scores exactly 1.0 on eqs. 9 and 10 for every family with a generator.

Each family's generator records the full target state with its problems; the episode scores against it. A
family whose generator has no target yet (target []) is scored against its goal, and checked here only for
success; once its generator fills the target, the test holds it to 1.0 on the target too.
"""

from __future__ import annotations

import shutil

import pytest

from pipeline.families import bundled_families, load_family
from pipeline.kinds import kind
from pipeline.records import Problem
from pipeline.sampling.draws import DraftSpec, DrawSpec, draw

GENERATED = [f for f in bundled_families() if load_family(f).generator and load_family(f).kind == "pddl"]
BLOCKSWORLD = ("bw_classic", "bw_hard", "bw_align")
PLANNER = {"planner_mode": "ff", "planner_timeout": 30.0, "memory_mb": 2048}


_MADE: dict[tuple[str, str], list[Problem]] = {}


def _problems(folder, family: str) -> list[Problem]:
    """One small problem per task type, as sample_problems writes them (records plus files under ``folder``)."""
    if (str(folder), family) not in _MADE:
        _MADE[str(folder), family] = _draw_problems(folder, family)
    return _MADE[str(folder), family]


def _draw_problems(folder, family: str) -> list[Problem]:
    fam = load_family(family)
    (folder / "domains" / family).mkdir(parents=True, exist_ok=True)
    shutil.copy(fam.domain_file, folder / "domains" / family / "domain.pddl")
    low, high = fam.size_range((1, 1))
    size = min(max(low, 4 if family in BLOCKSWORLD else 2), high)  # 4 blocks: bw_align leaves some facing open
    out = []
    for i, task_type in enumerate(fam.task_types or [""]):
        spec = DraftSpec(family, str(fam.domain_file), 0, i, size, task_type, 400, 30)
        d = draw(DrawSpec(spec, fam.labeler or "ff", 10.0, "ff", 10.0, 2048))
        assert d.labelled, d.detail
        pid = f"{family}-{i}"
        (folder / "problems" / f"{pid}.pddl").write_text(d.problem)
        out.append(
            Problem(
                id=pid,
                family=family,
                family_split=fam.family_split,
                split="eval",
                task_kind="pddl",
                task_type=d.task_type,
                size=d.size,
                reference_length=d.reference_length,
                optimal_length=None,
                optimal=d.optimal,
                length_bin="0-10",
                labeler=d.labeler,
                reference_plan=d.plan,
                key=pid,
                domain_file=f"domains/{family}/domain.pddl",
                problem_file=f"problems/{pid}.pddl",
                objects=d.objects,
                init=d.init,
                goal=d.goal,
                target=d.target,
            )
        )
    return out


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    path = tmp_path_factory.mktemp("pddl")
    (path / "problems").mkdir()
    return path


def _planner_score(problem: Problem, files, extract: str):
    k = kind("pddl")
    episode = k.episode(problem, files, {**PLANNER, "extract": extract})
    answer = k.oracle_answer(problem, files, PLANNER, episode.messages())
    assert answer.reason is None, answer.reason
    episode.feed(answer.output)
    assert episode.messages() is None
    return episode.score()


def test_every_bundled_blocksworld_family_has_a_generator():
    assert set(BLOCKSWORLD) <= set(GENERATED)


@pytest.mark.parametrize("family", GENERATED)
def test_the_planner_row_scores_one_on_success_and_progress(folder, family):
    for problem in _problems(folder, family):
        s = _planner_score(problem, folder, "strict")
        assert s.valid and s.goal_reached and s.success, (problem.id, s.reason)
        assert s.metrics["extract"] == "strict"
        if family in BLOCKSWORLD:
            assert problem.target, "the blocksworld generators record their target state"
        if problem.target:  # a family whose generator has no target yet is scored against its (partial) goal
            assert s.scored_against == "target" and s.progress_score == 1.0, (problem.id, s.reason)
        else:
            assert s.scored_against == "goal" and s.progress_score == s.goal_progress_score


def test_bw_align_partial_goals_score_one_on_the_target_below_one_on_the_goal(folder):
    problems = _problems(folder, "bw_align")
    partial = [p for p in problems if sum(g.startswith("(facing ") for g in p.goal) < p.size]
    assert partial  # size 4, one task type each: some block without a facing goal (seeded, so stable)
    for problem in partial:
        s = _planner_score(problem, folder, "lenient")
        assert s.success and s.progress_score == 1.0
        assert s.goal_progress_score < 1.0  # the old eq. 10: every block's facing against a few facing goals


def test_an_unknown_extractor_is_a_config_error(folder):
    from pipeline.errors import ConfigError

    (problem, *_) = _problems(folder, "bw_classic")
    with pytest.raises(ConfigError, match="eval.extract"):
        kind("pddl").episode(problem, folder, {"extract": "sloppy"})


def test_a_compact_episode_asks_in_the_compact_format_and_scores_a_correct_answer_one(folder):
    from pipeline.cot.compact import compact_answer, compact_chat
    from pipeline.problems import problem_task

    k = kind("pddl")
    for problem in _problems(folder, "bw_classic"):
        task = problem_task(problem, folder).strips
        episode = k.episode(problem, folder, {"extract": "strict", "format": "compact"})
        assert episode.messages() == compact_chat(task)
        episode.feed(compact_answer(task, problem.reference_plan, "symbolic"))
        s = episode.score()
        assert s.success and s.valid and s.progress_score == 1.0, (problem.id, s.reason)
    # the default is the paper's prompt: a row stored before cot.format existed is asked as it was
    assert "### General request###" in k.episode(problem, folder, {}).messages()[1]["content"]


def test_a_wrong_compact_answer_does_not_score_success(folder):
    from pipeline.cot.compact import plan_answer

    k = kind("pddl")
    problem = next(p for p in _problems(folder, "bw_classic") if len(p.reference_plan) >= 2)
    wrong = {"short": problem.reference_plan[:-1], "invalid": problem.reference_plan[1:]}
    for name, plan in wrong.items():
        episode = k.episode(problem, folder, {"extract": "lenient", "format": "compact"})
        episode.messages()
        episode.feed(plan_answer(plan))
        s = episode.score()
        assert not s.success and s.progress_score < 1.0, name
        assert (s.first_invalid_step is None) == (name == "short"), (name, s.reason)
    episode = k.episode(problem, folder, {"format": "compact"})
    episode.messages()
    episode.feed("(pick-up b1) and so on")  # no <FINAL> block
    assert not episode.score().success
