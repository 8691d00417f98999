"""benchmarks/gpu_check.py: its arguments, its one line per path and its exit status (fast), and the whole check on
CPU with the tiny model (slow: base_model, sft, grpo and evaluate run for real)."""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys

import pytest
from support.paths import REPO, load_benchmark

LINE = re.compile(r"^gpu_check (\w+): (PASS|FAIL|SKIP)  (\d+\.\d|-) tokens/s  \((\d+\.\d|-) s\)(  .+)?$")


@pytest.fixture(scope="module")
def gc():
    return load_benchmark("gpu_check")


def test_arguments_and_their_defaults_per_device(gc, tmp_path):
    cpu = gc.parse_args(["--device", "cpu"])
    assert (cpu.size, cpu.steps, cpu.wheels) == ("tiny", 2, None)
    cuda = gc.parse_args(["--device", "cuda", "--steps", "3", "--wheels", str(tmp_path)])
    assert (cuda.size, cuda.steps, cuda.wheels) == ("qwen-0.5b", 3, tmp_path)
    for bad in (["--device", "tpu"], [], ["--device", "cpu", "--steps", "0"], ["--device", "cpu", "--wheels", "nope"]):
        with pytest.raises(SystemExit) as err:
            gc.parse_args(bad)
        assert err.value.code == 2


def test_one_line_per_path_with_status_rate_and_seconds(gc):
    lines = [
        gc.Result("sft", "PASS", 1234.56, 8.04, "2 steps").line(),
        gc.Result("vllm", "SKIP", note="vLLM is not installed").line(),
    ]
    assert lines == [
        "gpu_check sft: PASS  1234.6 tokens/s  (8.0 s)  2 steps",
        "gpu_check vllm: SKIP  - tokens/s  (- s)  vLLM is not installed",
    ]
    assert all(LINE.match(line) for line in lines)


def test_a_missing_package_without_wheels_fails_the_check_and_names_it(gc, monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(gc.NEEDED, "no_such_module_p2e", "no-such-dist-p2e")
    assert gc.main(["--device", "cpu", "--keep", str(tmp_path)]) == 1
    out = capsys.readouterr().out.strip()
    assert (
        out
        == "gpu_check install: FAIL  - tokens/s  (- s)  missing no-such-dist-p2e: pass --wheels DIR with their wheels"
    )
    # from a wheels folder that lacks it: pip, with no index, says so and the check fails
    r = gc.install(tmp_path)
    assert r.status == "FAIL" and f"from {tmp_path}" in r.note


def test_cuda_asked_for_on_a_machine_without_one_fails(gc, tmp_path, capsys):
    import torch

    if torch.cuda.is_available():
        pytest.skip("this machine has a CUDA device")
    assert gc.main(["--device", "cuda", "--keep", str(tmp_path)]) == 1
    assert capsys.readouterr().out.splitlines()[-1].startswith("gpu_check device: FAIL")


@pytest.mark.slow  # base_model, sft, grpo and evaluate on the tiny model: ~3 min on 2 shared cores
def test_the_whole_check_passes_on_cpu_with_the_tiny_model(tmp_path):
    done = subprocess.run(
        [sys.executable, str(REPO / "benchmarks" / "gpu_check.py"), "--device", "cpu", "--keep", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    lines = done.stdout.strip().splitlines()
    assert done.returncode == 0, done.stdout + done.stderr[-3000:]
    assert [LINE.match(line).group(1, 2) for line in lines] == [
        ("install", "PASS"),
        ("sft", "PASS"),
        ("grpo", "PASS"),
        ("evaluate", "PASS"),
        ("vllm", "SKIP" if importlib.util.find_spec("vllm") is None else "PASS"),
    ]
    assert all(float(LINE.match(line).group(3)) > 0 for line in lines[1:4])
