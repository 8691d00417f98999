"""Domain generation: extract PDDL from LLM answers, check it with a validation suite, repair, prune."""
