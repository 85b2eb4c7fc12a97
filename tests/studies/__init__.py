"""Tests of tdsim.studies."""
