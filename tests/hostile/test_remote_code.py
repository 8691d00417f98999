"""A model folder that ships its own code (auto_map in config.json, a modeling_*.py) is never run unless the run
says trust_remote_code=true: left unset, transformers asked on standard input, and a piped "y" ran the folder's
code during stage=evaluate. Every loader of the pipeline refuses it with one line naming the key."""

from __future__ import annotations

import builtins
import json
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from pipeline.cot.card import token_counter
from pipeline.errors import RemoteCodeRefused
from pipeline.llm import make_llm
from pipeline.models import build_tiny_model
from pipeline.train.model import load_model, load_tokenizer

# Imported by transformers only when it runs the folder's code: the marker file says it did.
MODELING = """
from pathlib import Path
Path({marker!r}).write_text("ran")
from transformers import LlamaConfig, LlamaForCausalLM
class RemoteConfig(LlamaConfig):
    model_type = "p2e_remote"
class RemoteModel(LlamaForCausalLM):
    config_class = RemoteConfig
"""


@pytest.fixture(scope="module")
def remote_folder(tmp_path_factory) -> Path:
    """The tiny model, turned into a folder whose architecture exists only in its own modeling_remote.py."""
    root = tmp_path_factory.mktemp("remote")
    folder = build_tiny_model(root / "model", ["(on a b)", "(clear a)"], hidden_size=16, layers=1, heads=2)
    (folder / "modeling_remote.py").write_text(MODELING.format(marker=str(root / "ran")))
    config = json.loads((folder / "config.json").read_text())
    config.update(
        model_type="p2e_remote",
        architectures=["RemoteModel"],
        auto_map={"AutoConfig": "modeling_remote.RemoteConfig", "AutoModelForCausalLM": "modeling_remote.RemoteModel"},
    )
    (folder / "config.json").write_text(json.dumps(config))
    return folder


@pytest.fixture
def answers_yes(monkeypatch):
    """Standard input that says yes to anything (``yes | python -m pipeline ...``); counts the questions asked."""
    asked = []
    monkeypatch.setattr(builtins, "input", lambda prompt="": asked.append(prompt) or "y")
    return asked


def _loaders(folder: Path):
    path = str(folder)
    run = OmegaConf.create({"train": {"method": "full"}, "trust_remote_code": False})
    return {
        "llm (evaluate, make_cot, gen_domains)": lambda: make_llm(
            {"backend": "transformers", "model": path, "device": "cpu", "batch_size": 1}
        ),
        "training tokenizer": lambda: load_tokenizer(path, False),
        "training model": lambda: load_model(path, run, "fp32"),
        "dataset card tokenizer": lambda: token_counter(path),
    }


# The tokenizer of such a folder is transformers' own class (tokenizer_config.json names it): it loads without the
# folder's code. Unset, transformers asked anyway, and the "y" ran the folder's code.
TOKENIZERS = ("training tokenizer", "dataset card tokenizer")


@pytest.mark.parametrize("loader", list(_loaders(Path("x"))))
def test_a_folder_that_ships_its_own_code_never_runs_it_even_with_yes_on_stdin(remote_folder, answers_yes, loader):
    if loader in TOKENIZERS:
        _loaders(remote_folder)[loader]()
    else:
        with pytest.raises(RemoteCodeRefused) as raised:
            _loaders(remote_folder)[loader]()
        assert str(raised.value).startswith(f"{'llm.model=' if 'llm' in loader else 'model '}{remote_folder}: ")
        assert "runs only with trust_remote_code=true" in str(raised.value) and raised.value.exit_code == 2
    assert answers_yes == []  # nothing was asked on stdin
    assert not (remote_folder.parent / "ran").exists()  # and the folder's code never ran


def test_trust_remote_code_true_lets_the_folders_own_code_run(remote_folder, answers_yes, tmp_path, monkeypatch):
    import transformers.dynamic_module_utils as dynamic

    monkeypatch.setattr(dynamic, "HF_MODULES_CACHE", str(tmp_path / "modules"))  # not the user's cache
    monkeypatch.syspath_prepend(str(tmp_path / "modules"))
    marker = remote_folder.parent / "ran"
    try:
        make_llm(
            {"backend": "transformers", "model": str(remote_folder), "device": "cpu", "batch_size": 1},
            trust_remote_code=True,
        )
        assert marker.exists() and answers_yes == []
    finally:
        marker.unlink(missing_ok=True)
