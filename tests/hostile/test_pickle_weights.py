"""A model folder whose only weights are pickle (pytorch_model.bin) is refused before anything is unpickled:
unpickling runs whatever code the file holds. One line says safetensors are expected and how to convert, exit 2,
at every place a model is loaded (issue 30: it was a traceback)."""

from __future__ import annotations

from pathlib import Path

import pytest
from omegaconf import OmegaConf
from support.pipeline_run import config

from pipeline import runner
from pipeline.errors import PipelineError
from pipeline.models import build_tiny_model
from pipeline.models.weights import PickleWeightsRefused, pickle_only


@pytest.fixture(scope="module")
def pickle_folder(tmp_path_factory) -> Path:
    import torch
    from safetensors.torch import load_file

    folder = build_tiny_model(
        tmp_path_factory.mktemp("pickle") / "model", ["(on a b)"], hidden_size=16, layers=1, heads=2
    )
    (weights,) = folder.glob("*.safetensors")
    torch.save(load_file(weights), folder / "pytorch_model.bin")
    weights.unlink()
    return folder


@pytest.fixture
def unpickled(monkeypatch) -> list:
    """Every torch.load call (what reading pickle weights is): must stay empty."""
    import torch

    calls: list = []
    real = torch.load
    monkeypatch.setattr(torch, "load", lambda *a, **k: calls.append(a) or real(*a, **k))
    return calls


def _loaders(path: str):
    from pipeline.llm import make_llm
    from pipeline.llm.vllm_backend import VLLMBackend
    from pipeline.train.export import _merge
    from pipeline.train.model import load_model

    run = OmegaConf.create({"train": {"method": "full"}, "trust_remote_code": False})
    return {
        "llm=transformers": lambda: make_llm({"backend": "transformers", "model": path, "device": "cpu"}),
        "llm=vllm": lambda: VLLMBackend(path, "auto", 1, 0.5, None),
        "training model": lambda: load_model(path, run, "fp32"),
        "merging a LoRA adapter": lambda: _merge(path, Path(path) / "adapter", "float32", Path(path) / "out", False),
    }


@pytest.mark.parametrize("loader", list(_loaders("x")))
def test_pickle_only_weights_are_refused_at_every_loader_before_unpickling(pickle_folder, unpickled, loader):
    with pytest.raises(PickleWeightsRefused) as raised:
        _loaders(str(pickle_folder))[loader]()
    message = str(raised.value)
    assert f"{pickle_folder}: the folder's weights are pickle (pytorch_model.bin)" in message
    assert "safetensors expected" in message and ".save_pretrained(" in message and "\n" not in message
    assert raised.value.exit_code == 2 and unpickled == []


def test_model_path_with_pickle_weights_is_a_config_error_before_any_stage_runs(pickle_folder, tmp_path, unpickled):
    with pytest.raises(PipelineError) as raised:
        runner.run(config(tmp_path, "stage=base_model", "run=t", f"model.path={pickle_folder}"))
    assert raised.value.exit_code == 2 and f"model.path={pickle_folder}: the folder's weights are pickle" in str(
        raised.value
    )
    assert unpickled == [] and not (tmp_path / "t" / "base_model" / "manifest.json").exists()


def test_a_folder_with_safetensors_beside_a_pickle_file_is_not_refused(tmp_path):
    (tmp_path / "pytorch_model.bin").write_bytes(b"x")
    assert pickle_only(tmp_path) == "pytorch_model.bin"
    (tmp_path / "model.safetensors").write_bytes(b"x")  # transformers reads the safetensors one
    assert pickle_only(tmp_path) is None
