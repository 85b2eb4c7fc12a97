"""Tests of tdsim.io."""
