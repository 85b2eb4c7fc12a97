"""Tests of tdsim.viz."""
