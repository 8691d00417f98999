"""The cost estimate: generations and the most new tokens per stage and row, from the config alone."""

from __future__ import annotations

from hydra import compose, initialize_config_dir
from support.paths import REPO

from pipeline.cost import CostRow, estimate, format_estimate

SEEN = ["bw_classic", "bw_hard", "bw_align"]
UNSEEN = ["prepare_experiment", "reorganize_room", "machine_parts_assembly"]


def _compose(*overrides):
    with initialize_config_dir(str(REPO / "conf"), version_base="1.3"):
        return compose("config", overrides=list(overrides))


def test_every_llm_stage_and_row_is_counted():
    cfg = _compose(
        f"families=[{','.join(SEEN[:2] + UNSEEN[:1])}]",
        "gen_domains.source=llm",
        "gen_domains.max_repairs=2",
        "sample.n=100",
        "sample.eval_ratio=0.1",
        "++sample.counts={bw_hard: {train: 30, eval: 5}}",
        "cot.style=llm",
        "cot.plans=[optimal,suboptimal]",
        "cot.paraphrase=llm",
        "llm.model=m",
        "llm.sampling.max_new_tokens=1000",
        "eval.models=[base,sft,planner]",
        "eval.baselines=[plain,majority]",
        "eval.k=5",
        "eval.max_new_tokens=10",
        "eval.limit=50",
        "stages=null",
    )
    rows = {(r.stage, r.row): r for r in estimate(cfg)}
    assert rows[("gen_domains", "llm m")] == CostRow("gen_domains", "llm m", 3 * 3, 9 * 1000)
    # bw_classic: 90 train + 10 eval; bw_hard: its own counts 30 + 5; the unseen family is not trained on
    assert rows[("make_cot", "llm m (llm answers)")].generations == (100 + 35) * 2
    assert rows[("make_cot", "llm m (paraphrases)")].generations == (90 + 30) * 2  # train split only
    # eval set: 10 + 5 eval-split problems and the unseen family's 100, capped at eval.limit=50
    assert rows[("evaluate", "base")] == CostRow("evaluate", "base", 65, 650)
    assert rows[("evaluate", "sft+majority@5")].generations == 65 * 5
    assert not [r for r in rows.values() if r.row.startswith("planner")]


def test_only_the_stages_to_run_are_counted_and_template_cots_cost_nothing():
    cfg = _compose("stages=[sample_problems,solve,make_cot]", "cot.style=template", "cot.paraphrase=template")
    assert estimate(cfg) == []
    assert "generates nothing" in format_estimate([])


def test_with_a_benchmark_the_sets_sizes_are_counted():
    cfg = _compose(f"families=[{','.join(SEEN)}]", "++eval.benchmark=/bench", "eval.models=[sft]", "stages=[evaluate]")
    [row] = estimate(cfg)
    # The paper's bw_classic, bw_hard (3 x 200) and bw_align sets, and the three unseen families' (3 x 200): a
    # benchmark holds every family of its sets, whatever the training families are.
    assert row.generations == 100 + 600 + 200 + 3 * 200


def test_one_example_per_problem_is_one_cot_each():
    cfg = _compose("experiment=paper", "model.path=/models/q")
    answers = next(r for r in estimate(cfg) if r.stage == "make_cot" and "answers" in r.row)
    assert answers.generations == 2038 + 227 + 3048 + 340 + 719 + 80


def test_the_paper_experiment_prints_its_cost():
    cfg = _compose("experiment=paper", "model.path=/models/q")
    rows = estimate(cfg)
    stages = {r.stage for r in rows}
    assert {"make_cot", "evaluate"} <= stages
    assert all(
        r.max_tokens
        == r.generations
        * (int(cfg.eval.max_new_tokens) if r.stage == "evaluate" else int(cfg.llm.sampling.max_new_tokens))
        for r in rows
    )
    evaluated = {r.row.split("+")[0] for r in rows if r.stage == "evaluate"}
    assert evaluated == {str(m) for m in cfg.eval.models} - {"planner"}
    text = format_estimate(rows)
    assert text.splitlines()[-1].startswith("total") and f"{sum(r.generations for r in rows):,}" in text


def test_a_stage_gives_its_own_rows_and_a_plugin_stage_is_counted_too():
    from pipeline.stages import Stage, register, unregister

    @register
    class Asks(Stage):
        name = "asks_llm"
        requires = ("sample_problems",)

        def cost(self, cfg):
            return [CostRow(self.name, "llm m", 7, 70)]

    try:
        rows = estimate(_compose("stages=[asks_llm]", "cot.style=llm"))
        # the target and what it needs: sample_problems generates nothing, make_cot is not needed
        assert rows == [CostRow("asks_llm", "llm m", 7, 70)]
    finally:
        unregister("asks_llm")
