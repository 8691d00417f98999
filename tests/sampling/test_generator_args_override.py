"""sample.families.<name>.generator_args: a run's own generator settings for a family, training draws only."""

from __future__ import annotations

import json
from dataclasses import replace

from omegaconf import OmegaConf

from pipeline.families import load_family
from pipeline.sampling.draws import DraftSpec, DrawSpec, make_draft
from pipeline.sampling.quotas import _override_problems, as_sampled


def _spec(**more) -> DrawSpec:
    fam = load_family("bw_classic")
    draft = DraftSpec(str(fam.path), str(fam.domain_file), 0, 3, 5, "stack", 1, 1, **more)
    return DrawSpec(draft, "bw-optimal", 5, "ff", 5, 4096)


def test_an_empty_override_draws_and_keys_as_a_folder_without_generator_args():
    folder = _spec()  # bw_classic's family.yaml has goal_moves
    assert folder.draft.args() == load_family("bw_classic").generator_args != {}
    uniform = _spec(generator_args="{}")
    assert "generator_args" not in uniform.key_parts()  # the key a folder without them gives: old draws still hit
    assert "generator_args" in folder.key_parts()
    plain = replace(load_family("bw_classic"), generator_args={})
    assert uniform.draft.family_drawn() == plain
    same = _spec(generator_args=json.dumps(load_family("bw_classic").generator_args))
    assert same.key_parts() == folder.key_parts()  # the override that says what the folder says is the same draw
    assert make_draft(same.draft) == make_draft(folder.draft)
    differs = [
        i
        for i in range(12)
        if make_draft(replace(uniform.draft, index=i)) != make_draft(replace(folder.draft, index=i))
    ]
    assert differs  # the near-goal half of the folder's draws is not drawn without it


def test_the_quickstart_samples_bw_classic_uniformly_and_a_bad_override_is_named():
    sample = OmegaConf.create({"families": {"bw_classic": {"generator_args": {}}}})
    assert as_sampled(load_family("bw_classic"), sample).generator_args == {}
    assert _override_problems("bw_classic", {"generator_args": 3}) == [
        "sample.families.bw_classic.generator_args=3: expected a mapping of the generator's settings"
    ]
