"""The event-driven game (SimPy): one trial, alone or in lockstep."""

from tdsim.engine.game import *  # noqa: F403  (reshaped into role modules below)
