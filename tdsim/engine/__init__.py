"""The event-driven game (SimPy): one trial alone, in lockstep, or driven from outside.

Modules by role: `specification` (options, trial spec, result), `bodies` (intruder and
defender state), `contacts` (next-contact kernels), `rules` (what a contact means),
`decisions` (what a decider sees; pending decisions), `announcements` (arrivals announced
before they spawn: warning time), `assignment` (team rules: optimal, plug-ins; pending team
decisions), `epochs` (who decides when, the first-intruder rule, how a decision is applied),
`recorder` (rows from `schema`), `game` (SimPy wiring), `lockstep`, `driver` (decisions
answered from outside).
"""

from tdsim.engine.assignment import OptimalAssignment, PendingTeamDecision, TeamContext, TeamStrategy
from tdsim.engine.bodies import Defender, Intruder
from tdsim.engine.decisions import Announcement, Candidate, DecisionContext, PendingDecision, Ranking, Strategy
from tdsim.engine.driver import Decision, Driver
from tdsim.engine.game import Diverged, Game, run_trial
from tdsim.engine.lockstep import lockstep_compatible, run_lockstep
from tdsim.engine.specification import (
    LENGTH_TOL,
    OUTCOMES,
    TIME_TOL,
    EngineOptions,
    TeamSpec,
    TrialResult,
    TrialSpec,
    outcome_counts,
)

__all__ = [
    "LENGTH_TOL",
    "OUTCOMES",
    "TIME_TOL",
    "Announcement",
    "Candidate",
    "Decision",
    "DecisionContext",
    "Defender",
    "Diverged",
    "Driver",
    "EngineOptions",
    "Game",
    "Intruder",
    "OptimalAssignment",
    "PendingDecision",
    "PendingTeamDecision",
    "Ranking",
    "Strategy",
    "TeamContext",
    "TeamSpec",
    "TeamStrategy",
    "TrialResult",
    "TrialSpec",
    "lockstep_compatible",
    "outcome_counts",
    "run_lockstep",
    "run_trial",
]
