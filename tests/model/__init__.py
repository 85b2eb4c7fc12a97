"""Tests of tdsim.model."""
