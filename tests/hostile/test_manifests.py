"""A damaged upstream manifest (a truncated write, a file that is not a manifest) is exit 2 naming the file and
how to redo it (issue 30), not a JSONDecodeError traceback (exit 3) or a list read as a manifest."""

from __future__ import annotations

import pytest
from support.pipeline_run import config

from pipeline import runner
from pipeline.errors import InputFileError

COUNT = ("plugins=[support.stages]", "stage=count", "+count.n=4", "+count.power=2", "run=demo")


@pytest.mark.parametrize(
    "damage, said",
    [('{"config_hash": "ab', "manifest is unreadable"), ("[1, 2, 3]", "manifest is a JSON list, expected an object")],
)
def test_a_damaged_upstream_manifest_names_the_file_and_the_stage_to_redo(tmp_path, damage, said):
    runner.run(config(tmp_path, *COUNT))
    manifest = tmp_path / "demo" / "count" / "manifest.json"
    manifest.write_text(damage)
    with pytest.raises(InputFileError) as err:
        runner.run(config(tmp_path, *COUNT, "stage=after_count"))
    message = str(err.value)
    assert message.startswith(f"{manifest}: count's {said}") and "rerun `stage=count force=true`" in message
    assert not (tmp_path / "demo" / "after_count" / "manifest.json").exists()
