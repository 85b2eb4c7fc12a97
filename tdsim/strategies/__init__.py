"""Defender strategies: which capturable intruder to pursue (Algorithm 2), by name or dotted path."""

from tdsim.engine.decisions import Announcement, Candidate, DecisionContext, Strategy
from tdsim.strategies.builtin import EarliestEngagement, WeightedDistance, earliest_breach, nearest_agent
from tdsim.strategies.declining import Declining
from tdsim.strategies.linear_score import LinearScore
from tdsim.strategies.registry import make_strategy, register, registered, strategy_weight
from tdsim.strategies.rollout import Rollout

__all__ = [
    "Announcement",
    "Candidate",
    "DecisionContext",
    "Declining",
    "EarliestEngagement",
    "LinearScore",
    "Rollout",
    "Strategy",
    "WeightedDistance",
    "earliest_breach",
    "make_strategy",
    "nearest_agent",
    "register",
    "registered",
    "strategy_weight",
]
