from __future__ import annotations

from pathlib import Path

import pytest
import unified_planning
from support.paths import BLOCKSWORLD, FIXTURES, fixture_pair

from pipeline.errors import PDDLError, UnsupportedRequirementError
from pipeline.pddl import load_task, parse_domain, parse_task

UP_PDDL = Path(unified_planning.__file__).parent / "test" / "pddl"
BW = (BLOCKSWORLD / "domain.pddl").read_text()
P01 = (BLOCKSWORLD / "problems" / "p01.pddl").read_text()


@pytest.mark.parametrize("name", ["logistics_typed", "gripper_upper", "keys_neg"])
def test_supported_fixtures_parse(name):
    task = load_task(*fixture_pair(name))
    assert task.problem.actions
    assert task.strips.ground_actions()


def test_type_hierarchy_objects_of_supertype():
    task = load_task(*fixture_pair("logistics_typed")).strips
    assert task.objects_of_type("vehicle") == ["apn1", "tru1", "tru2"]
    assert set(task.objects_of_type("place")) == {"apt1", "apt2", "pos1", "pos2"}
    assert task.is_of_type("apt1", "object")
    assert not task.is_of_type("apt1", "location")


def test_upper_case_names_and_constants_are_lowered():
    task = load_task(*fixture_pair("gripper_upper"))
    assert {a.name for a in task.problem.actions} >= {"pick", "drop", "move-to-b"}
    assert task.strips.objects["rooma"] == "room"  # a domain constant
    assert task.domain_name == "gripper-upper"


def test_single_atom_effect_without_and():
    s = load_task(*fixture_pair("keys_neg")).strips.schemas["unlock"]
    assert [a.predicate for a in s.delete] == ["locked"] and not s.add


def test_untyped_domain_written_by_others():
    # unified-planning's own depot benchmark: untyped, static type predicates.
    task = load_task(UP_PDDL / "depot" / "domain.pddl", UP_PDDL / "depot" / "problem.pddl")
    assert len(task.strips.ground_actions()) > 0


@pytest.mark.parametrize(
    "file, requirement",
    [
        ("numeric.pddl", ":numeric-fluents"),
        ("numeric_undeclared.pddl", ":numeric-fluents"),
        ("durative.pddl", ":durative-actions"),
    ],
)
def test_unsupported_requirements_are_named(file, requirement):
    path = FIXTURES / "unsupported" / file
    with pytest.raises(UnsupportedRequirementError) as err:
        parse_domain(path.read_text(), str(path))
    assert err.value.requirement == requirement
    assert requirement in str(err.value)
    assert str(err.value).startswith(str(path) + ":")  # with a line where the text shows it


@pytest.mark.parametrize("domain", ["matchcellar"])  # durative; the ADL ones: test_ground_adl.py
def test_others_domains_outside_the_fragment_are_refused(domain):
    with pytest.raises(UnsupportedRequirementError):
        parse_domain((UP_PDDL / domain / "domain.pddl").read_text(), domain)


def test_syntax_error_has_file_line_col():
    broken = BW.replace("(holding ?x)\n    :effect", "(holding ?x\n    :effect")
    with pytest.raises(PDDLError) as err:
        parse_task(broken, P01, "dom.pddl", "prob.pddl")
    e = err.value
    assert (e.file, e.line) == ("dom.pddl", 16)
    assert "Expected ')'" in str(e) and str(e).startswith("dom.pddl:16:")


def test_undeclared_predicate_has_its_position():
    broken = BW.replace("(holding ?x)\n    :effect", "(holdin ?x)\n    :effect")
    with pytest.raises(PDDLError) as err:
        parse_task(broken, P01, "dom.pddl", "prob.pddl")
    assert (err.value.line, err.value.col) == (13, 19)
    assert "holdin" in str(err.value)


def test_problem_error_is_blamed_on_the_problem_file():
    with pytest.raises(PDDLError) as err:
        parse_task(BW, P01.replace("(on b c)", "(on b zz)"), "dom.pddl", "prob.pddl")
    assert err.value.file == "prob.pddl"
    assert err.value.line == 5


def test_missing_file_is_a_clear_error(tmp_path):
    from pipeline.errors import InputFileError

    with pytest.raises(InputFileError, match="no such file"):
        load_task(tmp_path / "nope.pddl", BLOCKSWORLD / "problems" / "p01.pddl")


def test_a_derived_rule_without_its_requirement_is_read_with_a_warning(caplog):
    # IPC's optical-telegraphs and philosophers use :derived and declare only :equality; Fast Downward and VAL read
    # them, and so do we, naming the requirement the domain should declare.
    path = FIXTURES / "derived_undeclared.pddl"
    with caplog.at_level("WARNING", logger="pipeline.pddl"):
        problem = parse_domain(path.read_text(), str(path))
    assert {f.name for f in problem.fluents} == {"p", "q"}
    assert any(
        f"{path}:4:3: a :derived rule" in r.getMessage() and ":derived-predicates" in r.getMessage()
        for r in caplog.records
    )
