"""Benchmarks of tdsim, each a script printing ratios measured in one run; the harness is ``python -m benchmarks``."""
