"""transformers backend: a local model folder, batched generation on CPU or GPU.

Prompts are built with the tokenizer's own chat template
(``add_generation_prompt=True``, plus ``chat_template_kwargs`` such as Qwen3's
``enable_thinking``) and left-padded, since a decoder-only model
continues from the right end of every row. Greedy when temperature is 0; else
sampling with torch seeded by the chunk's first row seed (batched sampling
draws all rows from one generator, so a sampled answer is reproducible for the
same batch and batch_size, not for the request on its own). Token counts come
from the tokenizer: prompt tokens without padding, completion tokens up to and
including the end-of-sequence token.
"""

from __future__ import annotations

import logging
from pathlib import Path

from pipeline.errors import LLMError, RemoteCodeRefused
from pipeline.llm.base import Backend
from pipeline.llm.types import Generation, apply_stop
from pipeline.llm.usage import Usage
from pipeline.models import remote_code, weights
from pipeline.models.context import limit as context_limit
from pipeline.models.context import prompt_problem

log = logging.getLogger("pipeline.llm")

TOKENIZER_FILES = ("tokenizer.json", "tokenizer_config.json", "tokenizer.model", "vocab.json")


def check_model_dir(model: str) -> Path:
    """Fail before importing torch or loading weights when the folder cannot be a model."""
    path = Path(model).expanduser()
    if not path.is_dir():
        raise LLMError(
            f"llm.model={model}: no such model folder (the transformers backend loads a local folder; "
            "download the model first or use llm=openai for a served one)"
        )
    if not any((path / f).is_file() for f in TOKENIZER_FILES):
        raise LLMError(f"llm.model={model}: the folder has no tokenizer (none of {', '.join(TOKENIZER_FILES)})")
    if not (path / "config.json").is_file():
        raise LLMError(f"llm.model={model}: the folder has no config.json, so it holds no transformers model")
    weights.refuse_pickle(path, f"llm.model={model}")
    return path


def _device(device: str) -> str:
    import torch

    if device == "auto":
        return "cuda" if torch.cuda.is_available() else "cpu"
    if device.startswith("cuda") and not torch.cuda.is_available():
        raise LLMError(f"llm.device={device}: no CUDA GPU is visible to torch; use llm.device=cpu or auto")
    return device


class TransformersBackend(Backend):
    backend = "transformers"

    def __init__(
        self,
        model: str,
        device: str,
        dtype: str,
        batch_size: int,
        usage: Usage | None = None,
        chat_template_kwargs: dict | None = None,
        trust_remote_code: bool = False,
    ):
        path = check_model_dir(model)
        super().__init__(str(model), usage, chat_template_kwargs)
        self.limit = context_limit(path)  # prompt + answer tokens the model takes (None: its config names none)
        self._warned: set[str] = set()
        import torch
        from transformers import AutoModelForCausalLM, AutoTokenizer

        self.torch = torch
        self.device = _device(device)
        self.batch_size = batch_size
        what = f"llm.model={model}"
        try:
            self.tokenizer = remote_code.load(AutoTokenizer.from_pretrained, path, trust_remote_code, what)
        except RemoteCodeRefused:
            raise
        except Exception as exc:  # noqa: BLE001 -- a broken tokenizer folder is the user's to fix: one line
            raise LLMError(f"llm.model={model}: cannot load its tokenizer: {exc}") from None
        if not getattr(self.tokenizer, "chat_template", None):
            raise LLMError(f"llm.model={model}: the tokenizer has no chat template to turn chats into prompts")
        self.tokenizer.padding_side = "left"
        if self.tokenizer.pad_token is None:
            self.tokenizer.pad_token = self.tokenizer.eos_token
        torch_dtype = "auto" if dtype == "auto" else getattr(torch, dtype)
        net = remote_code.load(
            AutoModelForCausalLM.from_pretrained,
            path,
            trust_remote_code,
            what,
            dtype=torch_dtype,
            **weights.LOAD_KWARGS,
        )
        self.net = net.to(self.device).eval()
        eos = self.net.generation_config.eos_token_id
        eos = eos if eos is not None else self.tokenizer.eos_token_id
        self.eos_ids = set(eos if isinstance(eos, list) else [eos]) - {None}

    def _generate(self, chats, params, seeds):
        out: list[Generation] = []
        for start in range(0, len(chats), self.batch_size):
            chunk = chats[start : start + self.batch_size]
            try:
                out.extend(self._chunk(chunk, params, seeds[start]))
            except RuntimeError as exc:  # out of memory and the like: these rows fail, the batch goes on
                if self.device.startswith("cuda"):
                    self.torch.cuda.empty_cache()
                out.extend(Generation.failed(f"generation failed: {exc}".splitlines()[0]) for _ in chunk)
        return out

    def _chunk(self, chunk, params, seed) -> list[Generation]:
        torch, tok = self.torch, self.tokenizer
        enc = tok.apply_chat_template(
            chunk,
            add_generation_prompt=True,
            tokenize=True,
            padding=True,
            return_tensors="pt",
            return_dict=True,
            **self.chat_template_kwargs,
        )
        longest = int(enc["attention_mask"].sum(dim=1).max())
        problem = prompt_problem(longest, params.max_new_tokens, self.limit, f"llm.model={self.model}")
        if problem and problem not in self._warned:
            # A warning, not an error: transformers generates past max_position_embeddings (RoPE has no table),
            # and the tiny smoke-test model's prompts are longer than it was built for. The budget itself was
            # refused before loading when it cannot fit (pipeline.llm.config.context_problems).
            self._warned.add(problem)
            log.warning("%s; answers past the context are unreliable", problem)
        enc = {k: v.to(self.device) for k, v in enc.items() if k in ("input_ids", "attention_mask")}
        kwargs = {"max_new_tokens": params.max_new_tokens, "pad_token_id": tok.pad_token_id, "repetition_penalty": 1.0}
        if params.temperature > 0:
            # Sampling exactly as configured: the model's own generation_config (top_k, ...) must not add to it.
            kwargs.update(
                do_sample=True,
                temperature=params.temperature,
                top_p=params.top_p,
                top_k=params.top_k,
                min_p=params.min_p,
            )
            torch.manual_seed(seed)
        else:
            kwargs.update(do_sample=False, temperature=None, top_p=None, top_k=None)
        if params.stop:
            kwargs.update(stop_strings=list(params.stop), tokenizer=tok)
        with torch.inference_mode():
            seqs = self.net.generate(**enc, **kwargs)
        prompt_len = enc["input_ids"].shape[1]
        gens = []
        for row, new in enumerate(seqs[:, prompt_len:].tolist()):
            n, ended = len(new), False
            for i, t in enumerate(new):
                if t in self.eos_ids:
                    n, ended = i + 1, True
                    break
            if not ended:  # rows that stopped early (stop strings) are padded on the right
                while n and new[n - 1] == tok.pad_token_id:
                    n -= 1
            text, stopped = apply_stop(tok.decode(new[:n], skip_special_tokens=True), params.stop)
            reason = "stop" if (ended or stopped or n < params.max_new_tokens) else "length"
            gens.append(Generation(text, int(enc["attention_mask"][row].sum()), n, reason))
        return gens
