"""Tests of tdsim.strategies."""
