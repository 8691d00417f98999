"""make_executor's choice (pipeline/executor.py) and the executor group's schema, without Ray installed: these run
in CI, which does not install the ray extra (tests/test_ray_executor.py runs Ray itself)."""

from __future__ import annotations

import sys
import types

import pytest
from omegaconf import OmegaConf
from support.pipeline_run import config

from pipeline.config import check_schema, stage_config
from pipeline.errors import ConfigError
from pipeline.executor import LocalExecutor, RayExecutor, make_executor


def test_the_default_is_the_local_pool_of_workers(tmp_path):
    ex = make_executor(config(tmp_path, "workers=3"))
    assert isinstance(ex, LocalExecutor) and ex.workers == 3


def test_a_config_without_the_group_gets_the_local_executor():
    ex = make_executor(OmegaConf.create({"workers": 2}))  # a config written before the executor group
    assert isinstance(ex, LocalExecutor) and ex.workers == 2


def test_ray_without_ray_installed_says_how_to_install_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` raises ImportError
    with pytest.raises(ConfigError, match=r"executor.kind=ray: Ray is not installed.*pip install -e '\.\[ray\]'"):
        make_executor(config(tmp_path, "executor=ray"))


def test_an_unknown_kind_is_a_config_error():
    with pytest.raises(ConfigError, match="executor.kind='dask': expected local or ray"):
        make_executor(OmegaConf.create({"workers": 1, "executor": {"kind": "dask"}}))


def test_the_schema_names_each_bad_key(tmp_path):
    cfg = config(
        tmp_path,
        "executor=ray",
        "executor.address=head",
        "executor.max_in_flight=0",
        "executor.num_cpus_per_task=0",
        "executor.kind=dask",
    )
    problems = "\n".join(check_schema(cfg))
    for key in (
        "executor.address='head'",
        "executor.max_in_flight=0",
        "executor.num_cpus_per_task=0",
        "executor.kind='dask'",
    ):
        assert key in problems
    assert check_schema(config(tmp_path, "executor=ray", "executor.address=auto")) == []
    assert check_schema(config(tmp_path, "executor=ray", "executor.address=ray://head:10001")) == []


def test_the_executor_changes_no_stage_hash(tmp_path):
    local = stage_config(config(tmp_path), None)
    on_ray = stage_config(config(tmp_path, "executor=ray", "executor.address=auto", "executor.max_in_flight=64"), None)
    assert local == on_ray and local["executor"] == {}


class FakeRay:
    """What RayExecutor asks of the ray module when it starts Ray: is_initialized, init, remote."""

    def __init__(self, refuse: bool = False):
        self.refuse, self.inits = refuse, []
        self.exceptions = types.SimpleNamespace(RayTaskError=RuntimeError)

    def is_initialized(self):
        return bool(self.inits)

    def init(self, **kwargs):
        if self.refuse:
            raise ConnectionError("no cluster at that address")
        self.inits.append(kwargs)

    def remote(self, fn):
        return types.SimpleNamespace(options=lambda **opts: (fn, opts))


def _started(monkeypatch, ex: RayExecutor, fake: FakeRay) -> dict:
    monkeypatch.setitem(sys.modules, "ray", fake)
    ex._ray()
    return fake.inits[-1]


def test_a_null_address_starts_a_ray_of_our_own_unless_ray_address_names_one(monkeypatch):
    # Ray's own default (address=None) would join the head /tmp/ray/ray_current_cluster last named, even a dead one.
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    ex = RayExecutor(max_retries=2, num_cpus_per_task=0.5)
    init = _started(monkeypatch, ex, FakeRay())
    assert init["address"] == "local" and init["include_dashboard"] is False
    assert ex._task[1] == {"num_cpus": 0.5, "max_retries": 2, "retry_exceptions": False}
    monkeypatch.setenv("RAY_ADDRESS", "10.0.0.1:6379")  # as `ray job submit` runs a command
    init = _started(monkeypatch, RayExecutor(), FakeRay())
    assert init["address"] == "10.0.0.1:6379" and "include_dashboard" not in init
    assert _started(monkeypatch, RayExecutor(address="auto"), FakeRay())["address"] == "auto"


def test_an_unreachable_cluster_is_a_config_error_naming_the_address(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", FakeRay(refuse=True))
    with pytest.raises(ConfigError, match="executor.address=ray://head:10001: cannot reach the Ray cluster"):
        RayExecutor(address="ray://head:10001")._ray()
