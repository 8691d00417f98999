"""vLLM backend: the offline ``vllm.LLM`` engine, for fast batched generation on GPUs.

vLLM is an optional extra (``pip install -e ".[vllm]"`` on a GPU machine), so it
is imported only when this backend is chosen, and its absence is a clear
``LLMError`` rather than an ImportError at import time of the pipeline. Every
row gets its own seed (``SamplingParams.seed``), so answers do not depend on
what else is in the batch.
"""

from __future__ import annotations

from pipeline.errors import ConfigError, LLMError, RemoteCodeRefused
from pipeline.llm.base import Backend
from pipeline.llm.types import Generation, apply_stop
from pipeline.llm.usage import Usage
from pipeline.models import remote_code, weights
from pipeline.models.context import limit as context_limit
from pipeline.models.context import prompt_problem

INSTALL_HINT = (
    'install the vllm extra on a GPU machine (pip install -e ".[vllm]"), or use llm=transformers or llm=openai'
)


def import_vllm():
    try:
        import vllm
    except ImportError:
        raise LLMError(f"the vllm backend needs the vllm package, which is not installed: {INSTALL_HINT}") from None
    except Exception as exc:  # noqa: BLE001 -- vllm present but broken (CUDA/driver mismatch): one clear line
        raise LLMError(f"the vllm package failed to import ({type(exc).__name__}: {exc}): {INSTALL_HINT}") from None
    return vllm


class VLLMBackend(Backend):
    backend = "vllm"

    def __init__(
        self,
        model: str,
        dtype: str,
        tensor_parallel_size: int,
        gpu_memory_utilization: float,
        max_model_len: int | None,
        usage: Usage | None = None,
        chat_template_kwargs: dict | None = None,
        trust_remote_code: bool = False,
    ):
        weights.refuse_pickle(model, f"llm.model={model}")  # a hub id (no local folder) passes: vLLM reads it
        self.vllm = import_vllm()
        super().__init__(str(model), usage, chat_template_kwargs)
        self.limit = context_limit(model, max_model_len)  # checked per batch: prompt + budget must fit
        engine_args = {
            "model": str(model),
            "dtype": dtype,
            "tensor_parallel_size": tensor_parallel_size,
            "gpu_memory_utilization": gpu_memory_utilization,
            "trust_remote_code": bool(trust_remote_code),  # the run's key: vLLM's own default may change
        }
        if max_model_len is not None:
            engine_args["max_model_len"] = max_model_len
        try:
            self.engine = self.vllm.LLM(**engine_args)
        except (OSError, ValueError) as exc:  # unknown model folder / id, bad engine settings
            if not trust_remote_code and remote_code.is_refusal(exc):
                raise RemoteCodeRefused(f"llm.model={model}") from None
            raise LLMError(f"vllm cannot load llm.model={model}: {exc}".splitlines()[0]) from None

    def _check_prompts(self, chats, params) -> None:
        """Every prompt and the budget must fit: vLLM would refuse a longer prompt or end its answer early."""
        if self.limit is None:
            return
        tok = self.engine.get_tokenizer()
        longest = 0
        for chat in chats:
            enc = tok.apply_chat_template(
                chat, add_generation_prompt=True, tokenize=True, return_dict=True, **self.chat_template_kwargs
            )
            longest = max(longest, len(enc["input_ids"] if hasattr(enc, "keys") else enc))
        problem = prompt_problem(longest, params.max_new_tokens, self.limit, f"llm.model={self.model}")
        if problem:
            raise ConfigError([problem])

    def _generate(self, chats, params, seeds):
        self._check_prompts(chats, params)
        sampling = [
            self.vllm.SamplingParams(
                temperature=params.temperature,
                top_p=params.top_p,
                top_k=params.top_k if params.top_k > 0 else -1,  # -1: no cut (0 is refused by older vLLMs)
                min_p=params.min_p,
                max_tokens=params.max_new_tokens,
                seed=seed,
                stop=list(params.stop) or None,
            )
            for seed in seeds
        ]
        extra = {"chat_template_kwargs": self.chat_template_kwargs} if self.chat_template_kwargs else {}
        outputs = self.engine.chat(chats, sampling_params=sampling, use_tqdm=False, add_generation_prompt=True, **extra)
        gens = []
        for out in outputs:
            best = out.outputs[0]
            text, stopped = apply_stop(best.text, params.stop)
            reason = "length" if best.finish_reason == "length" and not stopped else "stop"
            gens.append(Generation(text, len(out.prompt_token_ids or []), len(best.token_ids), reason))
        return gens
