"""The grid navigation task kind (R2C on MiniGrid): an LLM moves an agent square by square on a textual chessboard.

An episode (``Problem.data``: the house or BabyAI level, its instruction and subgoals;
:mod:`pipeline.worlds.houses`, :mod:`pipeline.worlds.babyai`) is played closed loop:
every turn the agent's own map, built from MiniGrid's egocentric views only
(:mod:`pipeline.worlds.semantic_map`), goes through the environment filter
(:mod:`pipeline.kinds.grid.chessboard`: M2C) into the R2C prompt
(:mod:`pipeline.kinds.grid.cotd`), and the answer's next position is played
(:mod:`pipeline.kinds.grid.session`). The stages:

- sample_problems: :mod:`pipeline.kinds.grid.sample` (layout-seed splits, oracle lengths);
- solve: the oracle episode (:func:`pipeline.kinds.grid.session.run_oracle`), every step's Turn kept;
- make_cot: one record a step (CoT-D answers, ``cot.style=template``; the coordinates alone, ``plan``), every
  claim checked against the board; a task-decomposition record per problem; preference pairs with an illegal
  and a legal-but-longer move as the rejected answers;
- evaluate: :class:`pipeline.kinds.grid.episode.GridEpisode`, with the oracle (``planner``) and the
  random-legal-move (``random``) rows;
- report: the "Grid navigation" section (:mod:`pipeline.kinds.grid.report`) and pictures of a few episodes
  (:mod:`pipeline.kinds.grid.report_plot`).

Settings: the ``grid`` config group (conf/grid/default.yaml) and ``report.grid_episodes``, their schema in
:mod:`pipeline.kinds.grid.schema`. minigrid is imported only when a grid family is used.
"""

from __future__ import annotations

from pipeline.errors import ConfigError
from pipeline.kinds import CotTurn, CotTurns, Pairs, TaskKind, register_kind
from pipeline.kinds.grid.schema import Grid, GridReport

STYLES = ("template", "plan")  # CoT-D answers, or the coordinates alone (Table 2's "- CoT")


@register_kind
class GridKind(TaskKind):
    name = "grid"
    config_group = "grid"
    config_schema = Grid
    report_keys = GridReport

    def check_family(self, family) -> list[str]:
        """The family's generator loads, and a house family's size range (as this run samples it) is one the
        generator draws: checked before any draw, each of which it would refuse."""
        from pipeline.families import MINIGRID, generator_problems
        from pipeline.kinds.grid.sample import DEFAULT_GENERATOR
        from pipeline.worlds.houses import MIN_SIZE

        problems = generator_problems(family, DEFAULT_GENERATOR, MINIGRID)
        if problems:
            return problems
        sizes = family.sizes or {}
        if (family.generator or DEFAULT_GENERATOR) != DEFAULT_GENERATOR or not sizes:
            return []
        lo, hi = sizes.get("min"), sizes.get("max")
        if not all(isinstance(v, int) and not isinstance(v, bool) for v in (lo, hi)):
            return [f"sizes={sizes!r}: expected whole numbers min and max (cells a side, walls included)"]
        if lo < MIN_SIZE or lo > hi:
            return [
                f"sizes={{min: {lo}, max: {hi}}}: expected {MIN_SIZE} <= min <= max (cells a side, the outer walls "
                "included; family.yaml sizes or sample.families.<family>.sizes)"
            ]
        return []

    def sample(self, ctx, family):
        from pipeline.kinds.grid.sample import sample_family

        return sample_family(ctx, family)

    def solve(self, problem, files, settings):
        from pipeline.kinds.grid.solve import solve_episode

        return solve_episode(problem, settings["grid"])

    def prompt(self, problem, files, fmt="paper"):
        """The first turn's question (make_cot and evaluate ask every turn's through the episode)."""
        from pipeline.kinds.grid.cotd import prompt
        from pipeline.kinds.grid.session import GridSession
        from pipeline.kinds.groups import group_config

        grid = group_config("grid")  # the prompt has no run's settings: conf/grid's defaults
        return prompt(GridSession(problem.data, grid).turn(), grid.rules, fmt)

    def cot_answer(self, problem, files, solution, style, settings, rng):
        raise ConfigError(["the grid kind answers one record a turn (cot_turns), not one a problem"])

    def cot_turns(self, problem, files, solution, style, settings, rng):
        from pipeline.kinds.grid.records import turn_records

        if style not in STYLES:
            raise ConfigError(
                [
                    (
                        f"cot.style={style}: the grid kind makes {' or '.join(STYLES)} records "
                        "(template: CoT-D answers; plan: the coordinates alone)"
                    )
                ]
            )
        turns, rejected = turn_records(problem, solution, style, settings)
        return CotTurns([CotTurn(*t) for t in turns], rejected)

    def preference_pairs(self, problem, files, records, settings):
        from pipeline.kinds.grid.records import preference_pairs

        return Pairs(*preference_pairs(problem, records, settings))

    def episode(self, problem, files, settings):
        from pipeline.kinds.grid.episode import GridEpisode

        return GridEpisode(problem.data, settings)

    def oracle_answer(self, problem, files, settings, messages):
        raise ConfigError(["the grid kind's oracle answers through its episode (GridEpisode.reference_answer)"])

    def report_keep(self, line):
        from pipeline.kinds.grid.report import is_grid_line

        return is_grid_line(line)

    def report_section(self, answers, view, out_dir):
        """The "Grid navigation" section (:mod:`pipeline.kinds.grid.report`) and ``report.grid_episodes`` episodes
        drawn (:mod:`pipeline.kinds.grid.report_plot`)."""
        from pipeline.kinds.grid.report import grid_answers, part
        from pipeline.kinds.grid.report_plot import write_all

        episodes = grid_answers(answers)
        # Always drawn: with plots off or no grid episodes it draws nothing and removes an earlier report's pictures.
        count = view.settings["grid_episodes"]
        drawn = write_all(episodes if view.plots else [], out_dir, count, view.dpi, list(view.models))
        return part(episodes, view, drawn)
