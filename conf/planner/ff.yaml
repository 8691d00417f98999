# Symbolic planner used by the stages (see pipeline/planners/__init__.py for the modes).
# lama-first (the default), lama, optimal and pyperplan inherit these settings and change only the mode.
mode: ff
timeout: 30        # seconds per call: solve's plans and evaluate's planner row
memory_mb: 4096    # per call (sample_problems' labelling calls too)
