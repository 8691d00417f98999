"""The PDDL kind's sampler: which domain it writes problems for, and what a draw's key covers."""

from __future__ import annotations

from pathlib import Path

from support.paths import REPO

from pipeline.families import load_family
from pipeline.kinds.pddl.sample import domain_source, draw_key
from pipeline.sampling.draws import DraftSpec, DrawSpec


class _Ctx:
    """What domain_source asks of the stage context."""

    def __init__(self, generated: Path | None):
        self.generated = generated

    def finished(self, stage: str) -> bool:
        return stage == "gen_domains" and self.generated is not None

    def path(self, stage: str, output: str) -> Path:
        assert (stage, output) == ("gen_domains", "domain_files")
        return self.generated


def test_the_generated_domain_when_gen_domains_made_one_else_the_reference(tmp_path):
    family = load_family("bw_classic")
    assert domain_source(_Ctx(None), family) == family.domain_file
    assert domain_source(_Ctx(tmp_path), family) == family.domain_file  # finished, but no domain for this family
    (tmp_path / "bw_classic").mkdir()
    (tmp_path / "bw_classic" / "domain.pddl").write_text(family.domain_file.read_text())
    assert domain_source(_Ctx(tmp_path), family) == tmp_path / "bw_classic" / "domain.pddl"


def test_a_draw_key_changes_with_the_spec_and_the_domain_text():
    domain = str(REPO / "domains" / "bw_classic" / "domain.pddl")
    spec = DrawSpec(DraftSpec("bw_classic", domain, 0, 0, 4, "stack", 400, 30), "bw-optimal", 5.0, "lama", 5.0, 4096)
    key = draw_key(spec, "h")
    assert key == draw_key(spec, "h")
    assert key != draw_key(spec, "other domain text")
    assert key != draw_key(DrawSpec(spec.draft, "optimal", 5.0, "lama", 5.0, 4096), "h")
    assert key != draw_key(DrawSpec(DraftSpec("bw_classic", domain, 0, 1, 4, "stack", 400, 30), "bw-optimal", 5.0,
                                    "lama", 5.0, 4096), "h")  # fmt: skip
