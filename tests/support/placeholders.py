"""Config options with placeholders the user must fill, and values that fill them, for the tests that compose
every option: the schema refuses them unset, which tests/test_eval_rows.py checks."""

FILLED: dict[str, tuple[str, ...]] = {
    "eval_rows=gpt4o": ("llm.base_url=http://localhost:8000/v1", "llm.model=gpt-4o"),
}
