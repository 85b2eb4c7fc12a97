"""Tests of tdsim.envs."""
