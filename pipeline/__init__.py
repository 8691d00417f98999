"""plan2evolve: LLM planning data engine, trainer and evaluator.

The import package is ``pipeline``; the distribution is ``plan2evolve``.
"""

from importlib import metadata as _metadata

try:
    __version__ = _metadata.version("plan2evolve")
except _metadata.PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"
