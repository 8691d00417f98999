"""The chain's order is the built-in order, whichever stage module a caller imported first."""

from __future__ import annotations

import subprocess
import sys

from pipeline.stages import chain


def test_chain_order_does_not_depend_on_import_order():
    code = (
        "import pipeline.stages.evaluate, pipeline.stages.make_cot, pipeline.stages.report\n"
        "from pipeline.stages import chain\nprint(' '.join(chain()))"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120)
    assert r.stdout.split() == chain()
    assert chain().index("make_cot") < chain().index("sft") < chain().index("evaluate") < chain().index("report")
