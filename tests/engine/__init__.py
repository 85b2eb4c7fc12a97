"""Tests of tdsim.engine."""
