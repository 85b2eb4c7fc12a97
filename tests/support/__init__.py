"""Helpers shared by the tests: synthetic games, hypothesis strategies, figure checks, a headless browser,
a plug-in strategy."""
