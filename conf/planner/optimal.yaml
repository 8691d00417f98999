# Symbolic planner used by the stages (see pipeline/planners/__init__.py for the modes).
mode: optimal
timeout: 60        # seconds per call
memory_mb: 4096    # per call
