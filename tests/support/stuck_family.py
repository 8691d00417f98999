"""A generator whose problems are all unsolvable (for the sampler's failure reporting)."""

from pipeline.generators import Draft


def generate(rng, size, task_type, family):
    n = rng.randint(1, 10**6)
    text = f"(define (problem s{n}) (:domain stuck) (:objects o{n}) (:init (p o{n})) (:goal (q o{n})))"
    return Draft(text, "stuck", size)
