"""Executor overhead: sample_problems + solve items per second with executor=local vs executor=ray, one run.

    python benchmarks/executor_overhead.py [--family bw_classic] [--n 100] [--workers 2] [--json PATH]

Each side runs ``python -m pipeline stage=sample_problems families=[F] sample.n=N``
then ``stage=solve`` in a fresh outputs folder, with the same config but the
executor; items are what the stage computed (sample_problems: draws, each a
generate-and-label planner call; solve: problems, each a planner call per mode):

- ``local``: the process pool of --workers processes;
- ``ray (own)``: ``executor=ray``, each stage starting a local Ray on its first
  map (what a user without a cluster pays; Ray's start-up is in the stage's time);
- ``ray (joined)``: ``executor=ray executor.address=HOST:PORT`` against a Ray
  head this script starts once (``ray start --head --block``), as on a cluster:
  per-task overhead only.

On this machine (2 cores) Ray cannot add cores, so what this measures is Ray's
overhead: task submission, serialising payloads and outcomes, worker start-up.
On a cluster the same per-item function scales with the cores; the per-item cost
(core-seconds per item, from the local run: seconds x workers / items) is what
predicts a cluster's throughput. The records are the same on every side (checked
here too: problems.jsonl byte for byte).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

STAGES = ("sample_problems", "solve")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run_side(out: Path, family: str, n: int, workers: int, executor: list[str], env: dict) -> dict:
    common = [
        f"outputs_dir={out}",
        "run=bench",
        f"workers={workers}",
        f"families=[{family}]",
        f"sample.n={n}",
        *executor,
    ]
    result: dict = {"stages": {}}
    t0 = time.monotonic()
    for stage in STAGES:
        s0 = time.monotonic()
        subprocess.run(
            [sys.executable, "-m", "pipeline", f"stage={stage}", *common],
            check=True,
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            timeout=1800,
        )
        wall = time.monotonic() - s0
        manifest = json.loads((out / "bench" / stage / "manifest.json").read_text())
        items = manifest["counts"]["computed"]
        seconds = manifest["timings"]["seconds"]
        result["stages"][stage] = {
            "items": items,
            "seconds": seconds,
            "command_seconds": wall,
            "items_per_second": items / seconds,
        }
    result["command_seconds"] = time.monotonic() - t0
    result["items"] = sum(s["items"] for s in result["stages"].values())
    result["seconds"] = sum(s["seconds"] for s in result["stages"].values())
    result["items_per_second"] = result["items"] / result["seconds"]
    result["problems"] = (out / "bench" / "sample_problems" / "problems.jsonl").read_bytes()
    return result


def start_head(tmp: Path, cpus: int, env: dict) -> tuple[subprocess.Popen, str]:
    """A Ray head of our own (stopped by its pid, not `ray stop`, which would end every Ray here)."""
    port = _free_port()
    ray_cli = Path(sys.executable).with_name("ray")
    head = subprocess.Popen(
        [
            str(ray_cli),
            "start",
            "--head",
            "--block",
            f"--port={port}",
            f"--num-cpus={cpus}",
            "--include-dashboard=false",
            "--disable-usage-stats",
        ],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    address = f"127.0.0.1:{port}"
    probe = "import ray, sys; ray.init(address=sys.argv[1]); ray.shutdown()"
    deadline = time.monotonic() + 120
    while subprocess.run([sys.executable, "-c", probe, address], env=env, capture_output=True, check=False).returncode:
        if head.poll() is not None or time.monotonic() > deadline:
            raise SystemExit(f"the Ray head did not start at {address}")
        time.sleep(1)
    return head, address


def stop_head(head: subprocess.Popen, address: str) -> None:
    head.send_signal(signal.SIGTERM)  # `ray start --block` stops the processes it started
    try:
        head.wait(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(head.pid, signal.SIGKILL)
    # Ray leaves the stopped head's address here, where a later bare ray.init() would try to join it.
    current = Path(tempfile.gettempdir()) / "ray" / "ray_current_cluster"
    if current.exists() and current.read_text().strip().endswith(":" + address.rsplit(":", 1)[1]):
        current.unlink()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--family", default="bw_classic")
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2, help="local pool size, and the joined Ray head's CPUs")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # `timeout` ends us: stop our Ray head first (finally)
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "RAY_USAGE_STATS_ENABLED": "0"}
    sides: dict[str, dict] = {}
    with tempfile.TemporaryDirectory(prefix="p2e-bench-executor-") as tmp:
        root = Path(tmp)
        sides["local"] = run_side(root / "local", args.family, args.n, args.workers, ["executor=local"], env)
        sides["ray (own)"] = run_side(root / "ray-own", args.family, args.n, args.workers, ["executor=ray"], env)
        head, address = start_head(root, args.workers, env)
        try:
            sides["ray (joined)"] = run_side(
                root / "ray-joined",
                args.family,
                args.n,
                args.workers,
                ["executor=ray", f"executor.address={address}"],
                env,
            )
        finally:
            stop_head(head, address)
    same = all(s.pop("problems") == sides["local"]["problems"] for s in list(sides.values())[1:])
    sides["local"].pop("problems")
    local = sides["local"]
    for side in sides.values():
        side["ratio_to_local"] = side["items_per_second"] / local["items_per_second"]
    per_item = {
        stage: local["stages"][stage]["seconds"] * args.workers / max(1, local["stages"][stage]["items"])
        for stage in STAGES
    }

    print(f"{args.family}, sample.n={args.n}, {args.workers} cores; problems.jsonl the same on every side: {same}\n")
    print("| executor | sample_problems items/s | solve items/s | both: items | seconds | items/s | vs local |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for name, s in sides.items():
        st = s["stages"]
        print(
            f"| {name} | {st['sample_problems']['items_per_second']:.1f} | {st['solve']['items_per_second']:.1f} | "
            f"{s['items']} | {s['seconds']:.1f} | {s['items_per_second']:.1f} | {s['ratio_to_local']:.2f}x |"
        )
    print("\nseconds are the stages' own (manifest timings: a stage starting its own Ray counts the start-up);")
    print("per-item cost (local): " + ", ".join(f"{k} {v:.3f} core-s/item" for k, v in per_item.items()))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(
            json.dumps(
                {
                    "family": args.family,
                    "n": args.n,
                    "workers": args.workers,
                    "same_problems": same,
                    "sides": sides,
                    "core_seconds_per_item": per_item,
                },
                indent=2,
            )
        )
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
