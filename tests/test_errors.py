"""The pipeline's errors survive the trip back from a worker process."""

import pickle

from pipeline.errors import ConfigError


def test_a_config_error_pickles_with_its_problems_intact():
    err = ConfigError(["scene.alpha=-1: expected a number >= 0", "eval.models: row 'x' unknown"])
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is ConfigError and back.problems == err.problems and str(back) == str(err)
