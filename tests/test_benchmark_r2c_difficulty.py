"""benchmarks/r2c_difficulty.py: the controls' figures of a grid family, and bad settings named by their key."""

from __future__ import annotations

import json

import pytest
from support.paths import load_benchmark

pytest.importorskip("minigrid")


@pytest.fixture(scope="module")
def bench():
    return load_benchmark("r2c_difficulty")


def test_rooms_are_easier_than_houses_on_every_figure(bench, tmp_path, capsys):
    got = {}
    for family in ("grid_room", "grid_house"):
        out = tmp_path / f"{family}.json"
        assert (
            bench.main([family, "--episodes", "12", "--seeds", "1", "--set", "rules.max_steps=24", "--json", str(out)])
            == 0
        )
        got[family] = json.loads(out.read_text())
    printed = capsys.readouterr().out
    assert "| target off the first board |" in printed and "random legal success at T=24" in printed
    room, house = got["grid_room"], got["grid_house"]
    assert room["episodes"] == house["episodes"] == 12 and room["T"] == 24
    assert room["explored_first"] > 0.9 > house["explored_first"]  # one room is seen whole at the first look
    assert room["target_off_first_board"] < house["target_off_first_board"]
    assert room["oracle_moves"]["mean"] < house["oracle_moves"]["mean"]
    assert 0.0 <= house["random_success"] < room["random_success"] <= 1.0


def test_a_bad_setting_is_one_line_naming_the_key(bench, capsys):
    assert bench.main(["grid_room", "--set", "perception=lidar"]) == 2
    err = capsys.readouterr().err
    assert "grid.perception='lidar': expected one of gt, noisy" in err
