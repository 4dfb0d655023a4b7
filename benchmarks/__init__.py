"""Benchmarks of fricxr; ``python -m benchmarks`` runs every speed budget (see run.py)."""
