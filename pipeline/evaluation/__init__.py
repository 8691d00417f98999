"""Evaluation: who answers (``rows``), how an answer is scored (``scoring``), and the summaries (``summary``)."""
