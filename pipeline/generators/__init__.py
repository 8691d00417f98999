"""Problem generators for task families."""
