"""The data engine's pieces: problem drafts, length bins and quotas, labelling, deduplication."""
