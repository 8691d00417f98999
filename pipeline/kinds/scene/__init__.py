"""The scene-graph object search task kind (OrionNav on MiniGrid): an LLM plans with a hierarchical scene graph.

A query (``Problem.data``: a procedural house (:mod:`pipeline.worlds.houses`), the agent's start, "find a mug" or
"find a kitchen", and its scenario A-D; :mod:`pipeline.kinds.scene.scenarios`) is played closed loop as OrionNav's
Algorithm 1 (:mod:`pipeline.kinds.scene.episode`): from MiniGrid's egocentric views the agent builds an occupancy
grid and an object map whose detections DBSCAN associates into instances (:mod:`pipeline.kinds.scene.mapping`),
clusters the objects into rooms (:mod:`pipeline.kinds.scene.rooms`), labels them (the LLM, or a room-type prior:
:mod:`pipeline.kinds.scene.labels`) and serialises the tree floor -> rooms -> objects
(:mod:`pipeline.kinds.scene.graph`)
into the planner prompt (:mod:`pipeline.kinds.scene.prompts`). The answer's command (goto / search_room /
explore_globally, :mod:`pipeline.kinds.scene.commands`) runs on an A* and frontier-exploration executor
(:mod:`pipeline.kinds.scene.executor`, :mod:`pipeline.kinds.scene.robot`, :mod:`pipeline.kinds.scene.frontiers`).

The stages: sample_problems (:mod:`pipeline.kinds.scene.sample`), solve (the expert's calls,
:mod:`pipeline.kinds.scene.solve`), make_cot (one checked record a call, preference pairs with worse commands:
:mod:`pipeline.kinds.scene.records`), evaluate (the episode, with the rows ``planner`` (the oracle with the true
map), ``expert``, ``frontier_search`` and ``object_map_search``), report (per-scenario tables with confidence
intervals, :mod:`pipeline.kinds.scene.report`; pictures of a few queries, :mod:`pipeline.kinds.scene.report_plot`).
Settings: the ``scene`` config group (conf/scene/default.yaml) and ``report.scene_episodes``, their schema in
:mod:`pipeline.kinds.scene.schema`. minigrid is imported only when a scene family is used.
"""

from __future__ import annotations

from pipeline.errors import ConfigError
from pipeline.kinds import CotTurn, CotTurns, Pairs, TaskKind, register_kind
from pipeline.kinds.scene.schema import Scene, SceneReport


@register_kind
class SceneKind(TaskKind):
    name = "scene"
    config_group = "scene"
    config_schema = Scene
    report_keys = SceneReport
    policies = ("expert", "frontier_search", "goto_if_seen", "object_map_rule", "random_valid")

    def sample(self, ctx, family):
        from pipeline.kinds.scene.sample import sample_family

        return sample_family(ctx, family)

    def solve(self, problem, files, settings):
        from pipeline.kinds.scene.solve import solve_query

        return solve_query(problem, settings["scene"])

    def prompt(self, problem, files, fmt="paper"):
        """The first call's question (make_cot and evaluate ask every call's through the episode)."""
        from pipeline.kinds.groups import group_config
        from pipeline.kinds.scene.episode import SceneEpisode

        # No run's settings here: conf/scene's defaults, the rooms labelled by the prior (no question first).
        scene = group_config("scene", {"labeler": "prior"})
        return SceneEpisode(problem.data, {"scene": scene, "format": fmt}).messages()

    def cot_answer(self, problem, files, solution, style, settings, rng):
        raise ConfigError(["the scene kind answers one record a planner call (cot_turns), not one a problem"])

    def cot_turns(self, problem, files, solution, style, settings, rng):
        from pipeline.kinds.scene.records import STYLES, turn_records

        if style not in STYLES:
            raise ConfigError(
                [
                    (
                        f"cot.style={style}: the scene kind makes {' or '.join(STYLES)} records "
                        "(template: reasoning and command; plan: the command alone)"
                    )
                ]
            )
        turns, rejected = turn_records(problem, solution, style, settings)
        return CotTurns([CotTurn(*t) for t in turns], rejected)

    def preference_pairs(self, problem, files, records, settings):
        from pipeline.kinds.scene.records import preference_pairs

        return Pairs(*preference_pairs(problem, records, settings))

    def episode(self, problem, files, settings):
        from pipeline.kinds.scene.episode import SceneEpisode

        return SceneEpisode(problem.data, settings)

    def oracle_answer(self, problem, files, settings, messages):
        raise ConfigError(["the scene kind's oracle answers through its episode (SceneEpisode.reference_answer)"])

    def report_keep(self, line):
        from pipeline.kinds.scene.report import is_scene_line

        return is_scene_line(line)

    def report_section(self, answers, view, out_dir):
        """The scene-graph search section (:mod:`pipeline.kinds.scene.report`) and ``report.scene_episodes``
        episodes drawn (:mod:`pipeline.kinds.scene.report_plot`)."""
        from pipeline.kinds.scene.report import part, scene_answers
        from pipeline.kinds.scene.report_plot import write_all

        episodes = scene_answers(answers)
        # Always drawn: with plots off or no scene episodes it draws nothing and removes an earlier report's pictures.
        count = view.settings["scene_episodes"]
        drawn = write_all(episodes if view.plots else [], out_dir, count, view.dpi, list(view.models))
        return part(episodes, view, drawn)

    def check_family(self, family):
        from pipeline.families import MINIGRID, generator_problems
        from pipeline.kinds.scene.sample import DEFAULT_GENERATOR

        return generator_problems(family, DEFAULT_GENERATOR, MINIGRID)
