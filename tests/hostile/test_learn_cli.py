"""pipeline.learn's numbers are checked as they are read (issue 30): `--sizes 5 2` was a traceback and
`--demos -3` wrote an empty domain; each is now exit 2 naming the option."""

from __future__ import annotations

import pytest

from pipeline.learn.__main__ import main


@pytest.mark.parametrize(
    "args, said",
    [
        (["learn", "bw_classic", "--sizes", "5", "2"], "--sizes 5 2: expected LO HI with 1 <= LO <= HI"),
        (["learn", "bw_classic", "--demos", "-3"], "argument --demos: expected a whole number >= 1, got '-3'"),
        (["eval", "bw_classic", "--problems", "0"], "argument --problems: expected a whole number >= 1, got '0'"),
        (
            ["learn", "bw_classic", "--timeout", "1e9"],
            "argument --timeout: expected a finite, positive number of seconds",
        ),
    ],
)
def test_bad_numbers_are_exit_2_naming_the_option(args, said, capsys, tmp_path):
    out = tmp_path / "learned.pddl"
    with pytest.raises(SystemExit) as exit_:
        main([*args, "--out", str(out)])
    assert exit_.value.code == 2 and said in capsys.readouterr().err
    assert not out.exists()
