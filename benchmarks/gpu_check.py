"""The first thing to run on a GPU machine: the pipeline's sft, grpo and evaluate stages, a few steps each.

    python benchmarks/gpu_check.py --device cuda [--size qwen-0.5b] [--wheels DIR] [--steps 5] [--keep DIR]
    python benchmarks/gpu_check.py --device cpu --size tiny        # the same paths on CPU (the tests run this)

Nothing comes from outside the machine. Packages the paths need that are missing (trl, peft, ...) are
installed from ``--wheels DIR`` (``pip install --no-index --find-links DIR``; vLLM too when a vllm wheel lies
there). The model is a Qwen2-architecture model built from its config with random weights and saved locally
by the tiny-model builder the tests and the base_model stage use (:func:`pipeline.models.tiny.build_tiny_model`):
``tiny`` (2 layers, CPU seconds) or ``qwen-0.5b`` (Qwen2.5-0.5B's layer shapes and vocabulary, ~0.5B
parameters). The run's sample_problems and make_cot outputs are the tests' compact bw_classic stand-ins
(tests/support/compact_run.py). Then the pipeline's own stages run in this process, as a run would run them:
base_model (the built folder as model.path), sft and grpo (bf16 on cuda, train.max_steps=--steps), evaluate
with eval.backend=transformers, and evaluate with eval.backend=vllm where vLLM imports. One line per path:

    gpu_check <path>: PASS|FAIL|SKIP  <tokens/s> tokens/s  (<seconds> s)  <what the number counts, or why>

sft's tokens/s is metrics.json's (the rows' tokens over trainer.train()); grpo's is the same count for its
prompts (the answers it samples are not in it); evaluate's is generated tokens over the stage's wall time,
model loading included. The exit status is 1 when any path fails (2 for bad arguments). At most 8 minutes
on one H100 with the defaults (docs/training.md, "A GPU check").
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import subprocess
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import NamedTuple

REPO = Path(__file__).resolve().parents[1]
for _p in (REPO, REPO / "tests"):  # the pipeline (as checked out) and the tests' stand-ins for earlier stages
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))

RUN = "gpu_check"
# The modules the paths import, and the distributions that provide them (what --wheels installs).
NEEDED = {
    "torch": "torch",
    "transformers": "transformers",
    "trl": "trl",
    "peft": "peft",
    "datasets": "datasets",
    "accelerate": "accelerate",
    "huggingface_hub": "huggingface_hub",
}
# build_tiny_model's settings per --size. qwen-0.5b: Qwen2.5-0.5B's hidden size, layers, heads, grouped-query
# heads, MLP width and vocabulary (the tokenizer is the builder's small BPE; the embedding has the real rows).
SIZES = {
    "tiny": {"hidden_size": 64, "layers": 2, "heads": 4, "kv_heads": 2, "vocab_size": 512},
    "qwen-0.5b": {
        "hidden_size": 896,
        "layers": 24,
        "heads": 14,
        "kv_heads": 2,
        "intermediate_size": 4864,
        "vocab_size": 512,
        "model_vocab_size": 151936,
    },
}
PATHS = ("sft", "grpo", "evaluate", "vllm")


class Result(NamedTuple):  # a NamedTuple, not a dataclass: the tests load this script by path, outside sys.modules
    path: str
    status: str  # PASS | FAIL | SKIP
    tokens_per_second: float | None = None
    seconds: float | None = None
    note: str = ""

    def line(self) -> str:
        rate = f"{self.tokens_per_second:.1f} tokens/s" if self.tokens_per_second is not None else "- tokens/s"
        secs = f"({self.seconds:.1f} s)" if self.seconds is not None else "(- s)"
        return f"gpu_check {self.path}: {self.status}  {rate}  {secs}  {self.note}".rstrip()


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--device", choices=("cpu", "cuda"), required=True)
    ap.add_argument("--size", choices=tuple(SIZES), help="the model (default: tiny on cpu, qwen-0.5b on cuda)")
    ap.add_argument("--wheels", type=Path, help="a folder of wheels: missing packages are installed from it only")
    ap.add_argument("--steps", type=int, default=None, help="optimizer steps of sft and of grpo (cpu 2, cuda 5)")
    ap.add_argument("--keep", type=Path, help="run in this folder and keep it (default: a temporary folder)")
    a = ap.parse_args(argv)
    if a.steps is not None and a.steps < 1:
        ap.error("--steps: expected a whole number >= 1")
    if a.wheels is not None and not a.wheels.is_dir():
        ap.error(f"--wheels {a.wheels}: no such folder")
    a.size = a.size or ("tiny" if a.device == "cpu" else "qwen-0.5b")
    a.steps = a.steps or (2 if a.device == "cpu" else 5)
    return a


def missing(modules: dict[str, str]) -> list[str]:
    """The distributions of ``modules`` that do not import here."""
    return [dist for module, dist in modules.items() if importlib.util.find_spec(module) is None]


def install(wheels: Path | None) -> Result:
    """Install what is missing from ``wheels`` alone (no index): the GPU machine may reach no registry."""
    lacking = missing(NEEDED)
    if wheels is not None and missing({"vllm": "vllm"}) and any(wheels.glob("vllm-*.whl")):
        lacking.append("vllm")
    if not lacking:
        return Result("install", "PASS", note="nothing missing")
    if wheels is None:
        return Result("install", "FAIL", note=f"missing {', '.join(lacking)}: pass --wheels DIR with their wheels")
    cmd = [sys.executable, "-m", "pip", "install", "--no-index", "--find-links", str(wheels), *lacking]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["pip failed"])[-1]
        return Result("install", "FAIL", note=f"pip install {' '.join(lacking)} from {wheels}: {last}")
    importlib.invalidate_caches()
    return Result("install", "PASS", note=f"installed {', '.join(lacking)} from {wheels}")


def build_model(folder: Path, size: str) -> Path:
    """The Qwen2-architecture model of ``size``, random weights, its tokenizer trained on the run's texts."""
    from pipeline.cot.datasets import load_datasets
    from pipeline.models.tiny import build_tiny_model

    sft = load_datasets(folder / RUN / "make_cot", "sft")
    texts = [m["content"] for split in ("train", "eval") for row in sft[split] for m in row["messages"]]
    return build_tiny_model(folder / "model", texts, architecture="qwen2", max_positions=2048, **SIZES[size])


def overrides(a: argparse.Namespace, model: Path) -> list[str]:
    """What every stage of the check runs with: the built model, short sequences, bf16 on cuda."""
    answer = 64 if a.device == "cpu" else 256
    return [
        f"run={RUN}",
        "train=tiny",  # full fine-tuning, the tiny preset's step sizes; model.path replaces its tiny model
        f"model.path={model}",
        "train.max_length=1024",
        f"train.max_steps={a.steps}",
        f"train.precision={'bf16' if a.device == 'cuda' else 'fp32'}",
        "train.save_steps=100000",
        "train.per_device_batch_size=4",
        "train.grpo.num_generations=4",
        "train.grpo.per_device_batch_size=8",
        f"train.grpo.max_completion_length={answer}",
        "train.init=sft",
        "eval.models=[sft]",
        f"eval.max_new_tokens={answer}",
        f"eval.device={a.device}",
        "eval.batch_size=8",
        "force=true",
    ]


def _failed(path: str, exc: BaseException, t0: float) -> Result:
    traceback.print_exc(file=sys.stderr)  # the whole story for the log; the line says what it was
    message = (str(exc).strip().splitlines() or [""])[0][:200]
    return Result(path, "FAIL", seconds=time.monotonic() - t0, note=f"{type(exc).__name__}: {message}")


def train_path(out: Path, common: list[str], method: str) -> Result:
    from support.pipeline_run import run_stage

    # grpo's end-of-training evaluation samples answers for every eval prompt: the evaluate path measures that
    own = ["train.eval=false"] if method == "grpo" else []
    t0 = time.monotonic()
    try:
        run_stage(out, f"stage={method}", *common, *own)
        metrics = json.loads((out / RUN / method / "metrics.json").read_text())
    except Exception as exc:  # the check goes on to the next path and says what failed
        return _failed(method, exc, t0)
    what = "rows' tokens" if method == "sft" else "prompt tokens (sampled answers not counted)"
    note = f"{metrics['steps']} steps, {metrics['precision']}, {what}"
    return Result(method, "PASS", metrics["tokens_per_second"], metrics["seconds"], note)


def evaluate_path(out: Path, common: list[str], backend: str) -> Result:
    from support.pipeline_run import run_stage

    path = "evaluate" if backend == "transformers" else "vllm"
    t0 = time.monotonic()
    try:
        run_stage(out, "stage=evaluate", *common, f"eval.backend={backend}")
        seconds = time.monotonic() - t0
        rows = [json.loads(line) for line in (out / RUN / "evaluate" / "results.jsonl").open()]
    except Exception as exc:
        return _failed(path, exc, t0)
    tokens = sum(int(r.get("tokens") or 0) for r in rows)
    if not rows or tokens == 0:
        return Result(path, "FAIL", seconds=seconds, note=f"{len(rows)} answers, {tokens} tokens generated")
    note = f"{len(rows)} answers through {backend}, generated tokens incl. model load"
    return Result(path, "PASS", round(tokens / seconds, 1), seconds, note)


def check(a: argparse.Namespace, out: Path) -> list[Result]:
    results = [install(a.wheels)]
    if results[0].status == "FAIL":
        return results
    import torch

    if a.device == "cuda" and not torch.cuda.is_available():
        return [*results, Result("device", "FAIL", note="--device cuda: torch sees no CUDA device")]
    from support.compact_run import write_compact_run
    from support.pipeline_run import run_stage

    write_compact_run(out, RUN, n_eval=3)
    model = build_model(out, a.size)
    common = overrides(a, model)
    run_stage(out, "stage=base_model", *common)
    results.append(train_path(out, common, "sft"))
    if results[-1].status == "PASS":
        results.append(train_path(out, common, "grpo"))
        results.append(evaluate_path(out, common, "transformers"))
        if importlib.util.find_spec("vllm") is None:
            results.append(Result("vllm", "SKIP", note="vLLM is not installed"))
        else:
            results.append(evaluate_path(out, common, "vllm"))
    else:
        results += [Result(p, "FAIL", note="not run: sft failed") for p in ("grpo", "evaluate", "vllm")]
    return results


def main(argv: list[str] | None = None) -> int:
    a = parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="gpu_check-") as tmp:
        out = a.keep or Path(tmp)
        out.mkdir(parents=True, exist_ok=True)
        try:
            results = check(a, out)
        except Exception as exc:  # the data, the model or base_model: nothing else can run
            results = [_failed("setup", exc, time.monotonic())]
    for r in results:
        print(r.line(), flush=True)
    return 1 if any(r.status == "FAIL" for r in results) else 0


if __name__ == "__main__":
    sys.exit(main())
