"""Tests of the command line (tdsim.cli) that no single layer owns: faults and signals seen from outside."""
