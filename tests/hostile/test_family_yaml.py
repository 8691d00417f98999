"""A bad family.yaml is refused before any draw: one line naming the file (and the line where YAML gives it)
and the key, exit 2; not an IndexError or UnicodeDecodeError (exit 3), not 75 failed draws (exit 1), not a
silent run of what the user did not mean (issue 30)."""

from __future__ import annotations

import shutil

import pytest
from support.pipeline_run import config

from pipeline import runner
from pipeline.errors import PipelineError
from pipeline.families import DOMAINS_DIR as DOMAINS

BW = "generator: pipeline.generators.blocksworld:generate\nsizes: {min: 3, max: 5}\n"
BAD = "support.misbehaving_family"

CASES = {
    "reversed sizes": (
        "generator: pipeline.generators.blocksworld:generate\nsizes: {min: 8, max: 3}\n",
        "family.yaml:2: sizes={'min': 8, 'max': 3}: expected min <= max",
    ),
    "negative sizes": (
        "generator: pipeline.generators.blocksworld:generate\nsizes: {min: -3, max: 5}\n",
        "family.yaml:2: sizes.min=-3: expected a whole number >= 1",
    ),
    "float sizes": (
        "generator: pipeline.generators.blocksworld:generate\nsizes: {min: 3.5, max: 5}\n",
        "family.yaml:2: sizes.min=3.5: expected a whole number >= 1",
    ),
    "task_types as one text": (BW + "task_types: stack\n", "family.yaml:3: task_types='stack': expected a list"),
    "unknown task type": (
        BW + "task_types: [stack, fly]\n",
        "family.yaml: task_types: fly not drawn by 'pipeline.generators.blocksworld:generate' (it draws stack,",
    ),
    "negative length.max": (BW + "length: {max: -1}\n", "family.yaml: length.max=-1: expected a whole number >= 0"),
    "duplicate key": (BW + "sizes: {min: 3, max: 4}\n", "family.yaml:3: key sizes is given twice (first on line 2)"),
    "vocabulary a number": (BW + "vocabulary: 12\n", "family.yaml:3: vocabulary=12: expected a mapping of name lists"),
    "missing generator module": (
        "generator: no_such_module_p2e:generate\nsizes: {min: 3, max: 5}\n",
        "family.yaml: generator 'no_such_module_p2e:generate' cannot be loaded: No module named",
    ),
    "generator of the wrong signature": (
        f"generator: {BAD}:two_arguments\nsizes: {{min: 3, max: 5}}\n",
        f"family.yaml: generator '{BAD}:two_arguments' takes (rng, size); it is called with 4 arguments",
    ),
    "generator that returns a dict": (
        f"generator: {BAD}:returns_dict\nsizes: {{min: 3, max: 5}}\n",
        f"family.yaml: generator: {BAD}:returns_dict returned a dict, expected a pipeline.generators.Draft",
    ),
    "binary file": (b"\xff\xfe\x00\x81", "family.yaml: not UTF-8 text (byte 0)"),
}


@pytest.mark.parametrize("case", CASES)
def test_a_bad_family_yaml_is_one_line_naming_file_and_key_exit_2_before_any_draw(tmp_path, case):
    text, expected = CASES[case]
    folder = tmp_path / "fam"
    shutil.copytree(DOMAINS / "bw_classic", folder)
    (folder / "family.yaml").write_bytes(text if isinstance(text, bytes) else text.encode())
    cfg = config(tmp_path, "stage=sample_problems", "run=t", f"families=[{folder}]", "sample.n=2")
    with pytest.raises(PipelineError) as err:
        runner.run(cfg)
    assert err.value.exit_code == 2
    assert f"{folder}/{expected}" in str(err.value)
    assert "Traceback" not in str(err.value) and len(str(err.value).splitlines()) <= 2  # ConfigError: head + line
    stage = tmp_path / "t" / "sample_problems"
    assert not (stage / "manifest.json").exists()
    if case != "generator that returns a dict":  # that one is told at its first draw, and that draw is not kept
        assert not (stage / "cache.jsonl").exists() and not (stage / "rejected.jsonl").exists()


def test_the_bundled_families_pass_the_check():
    from pipeline.families import bundled_families, load_family

    for name in bundled_families():
        load_family(name)
