"""Benchmarks behind ``make bench``; figures go to docs/benchmarks.md."""
