"""Run pyperplan on one task and print the result as JSON (invoked as a subprocess).

pyperplan is pure Python and cannot be interrupted from inside, so it runs in a
process of its own that the caller can kill with its group.
usage: python -m pipeline.planners.pyperplan_worker DOMAIN PROBLEM SEARCH HEURISTIC
"""

from __future__ import annotations

import json
import logging
import sys
import time


def main(argv: list[str]) -> int:
    domain, problem, search_name, heuristic_name = argv
    from pyperplan import planner

    logging.disable(logging.CRITICAL)
    try:
        parsed = planner._parse(domain, problem)
        task = planner._ground(parsed)
    except Exception as exc:  # noqa: BLE001 - pyperplan's parser raises plain exceptions for unsupported PDDL
        print(json.dumps({"status": "error", "message": f"pyperplan cannot read the task: {exc}"}))
        return 0
    start = time.process_time()
    heuristic = planner.HEURISTICS[heuristic_name](task)
    search = planner.SEARCHES[search_name]
    # Helpful actions (FF's preferred operators) prune enforced hill-climbing, as in FF.
    helpful = search_name == "ehs" and heuristic_name == "hff"
    solution = planner._search(task, search, heuristic, use_preferred_ops=helpful)
    if solution is None and search_name == "ehs":
        # FF's fallback: enforced hill-climbing is incomplete, greedy best-first is not.
        solution = planner._search(task, planner.SEARCHES["gbf"], heuristic)
    seconds = time.process_time() - start
    if solution is None:
        print(json.dumps({"status": "unsolvable", "search_seconds": seconds}))
    else:
        print(json.dumps({"status": "solved", "plan": [op.name for op in solution], "search_seconds": seconds}))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
