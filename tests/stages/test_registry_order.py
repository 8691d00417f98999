"""The chain's order is the built-in order, whichever stage module a caller imported first."""

from __future__ import annotations

import subprocess
import sys

import pytest
from omegaconf import OmegaConf

from pipeline.errors import ConfigError, PipelineError
from pipeline.outputs import Output
from pipeline.stages import Stage, chain, register, registry, unregister


def test_chain_order_does_not_depend_on_import_order():
    code = (
        "import pipeline.stages.evaluate, pipeline.stages.make_cot, pipeline.stages.report\n"
        "from pipeline.stages import chain\nprint(' '.join(chain()))"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120)
    assert r.stdout.split() == chain()
    assert chain().index("make_cot") < chain().index("sft") < chain().index("evaluate") < chain().index("report")


# ---- the derived order ---------------------------------------------------------------------------------------


@pytest.fixture
def plugin_stages():
    """Plugin stages registered in the wrong order on purpose: the chain orders them by what they read."""
    made = []

    def make(name, requires=(), optional=()):
        cls = type(f"S_{name}", (Stage,), {"name": name, "requires": requires, "optional": optional, "outputs": ()})
        register(cls)
        made.append(name)
        return cls

    yield make
    for name in made:
        unregister(name)


def _cfg(stages=None, **more):
    return OmegaConf.create({"stages": stages, **more})


def test_the_chain_is_todays_order_and_every_stage_runs_after_what_it_may_read():
    names = chain()
    assert names[:6] == ["gen_domains", "benchmark", "sample_problems", "solve", "make_cot", "base_model"]
    assert names[-2:] == ["evaluate", "report"]
    stages = registry()
    for i, name in enumerate(names):
        assert set(stages[name]().after()) <= set(names[:i]), name


def test_a_plugin_stage_runs_after_what_it_reads_whatever_its_registration_order(plugin_stages):
    plugin_stages("p_last", requires=("p_first",))
    plugin_stages("p_first", requires=("sample_problems",))
    names = chain()
    assert names.index("sample_problems") < names.index("p_first") < names.index("p_last")
    # stage=all with targets: the targets and what they need, nothing else
    assert chain(_cfg(["p_last"])) == ["sample_problems", "p_first", "p_last"]
    assert chain(_cfg(["p_first", "p_last"])) == ["sample_problems", "p_first", "p_last"]


def test_an_optional_upstream_runs_only_when_named(plugin_stages):
    plugin_stages("p_reader", optional=("p_extra",))
    plugin_stages("p_extra")
    assert chain(_cfg(["p_reader"])) == ["p_reader"]
    assert chain(_cfg(["p_reader", "p_extra"])) == ["p_extra", "p_reader"]  # named: it runs first


def test_unknown_targets_and_cycles_are_config_errors(plugin_stages):
    with pytest.raises(ConfigError, match="stages: unknown stage.*nope"):
        chain(_cfg(["nope"]))
    plugin_stages("p_lost", requires=("p_nowhere",))
    with pytest.raises(ConfigError, match="stage 'p_lost' reads unknown stage 'p_nowhere'"):
        chain(_cfg(["p_lost"]))
    unregister("p_lost")
    plugin_stages("p_a", requires=("p_b",))
    plugin_stages("p_b", requires=("p_a",))
    with pytest.raises(ConfigError, match="p_a, p_b read each other in a cycle"):
        chain()


# ---- output handles ------------------------------------------------------------------------------------------


def test_outputs_are_handles_bound_to_their_stage():
    from pipeline.stages.evaluate import Evaluate
    from pipeline.stages.sample_problems import SampleProblems

    assert SampleProblems.problems.stage == "sample_problems" and SampleProblems.problems.file == "problems.jsonl"
    assert SampleProblems.outputs == (SampleProblems.problems, SampleProblems.pddl)  # declaration order: main first
    assert Evaluate.output("summary") is Evaluate.summary
    # every training stage declares the same outputs, each bound to its own stage
    assert registry()["sft"].model.stage == "sft" and registry()["grpo"].model.stage == "grpo"
    with pytest.raises(PipelineError, match="stage 'evaluate' declares no output 'nothing' .*results, summary"):
        Evaluate.output("nothing")


def test_a_handle_named_unlike_its_attribute_or_hiding_a_method_is_refused():
    with pytest.raises(TypeError, match="name them alike"):
        type("Bad", (Stage,), {"name": "bad", "problems": Output("problemz", "p.jsonl", format="json")})
    with pytest.raises(TypeError, match="would hide"):
        type("Bad", (Stage,), {"name": "bad", "outputs": (Output("run", "run.json", format="json"),)})
