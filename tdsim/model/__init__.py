"""The model: parameters, closed-form geometry, certified root finding, the engagement solver,
arrival processes and bounds. Pure functions and frozen values: no SimPy, no files."""
