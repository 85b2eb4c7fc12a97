"""Tests of tdsim.analysis."""
