"""Evaluation: genomes compiled to one batched network, observations and actions encoded
for it, episodes run in this process, in worker processes or on Ray, and their results
scored as objectives; the assessment of a trained policy on seeded episodes and suites."""
