"""Benchmarks: each `bench/<area>.py` has a `main(argv)` that prints its figures beside a baseline."""
