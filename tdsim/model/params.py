"""Game parameters: the four numbers that fix the geometry of the game.

`GameParams` is a frozen dataclass validated on construction; every derived
quantity is a property computed from the four fields, never a stored copy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from tdsim.model.numeric_limits import scale_problems
from tdsim.model.tolerances import EPS, NOISE_ULPS, SEARCH_RESOLUTION

FIELDS = ("target_radius", "sensing_radius", "tsr_width", "speed_ratio")
"""The four numbers of a game, in order."""


class ParameterError(ValueError):
    """Raised for inadmissible game parameters; the message names field, value and rule."""


@dataclass(frozen=True, slots=True)
class GameParams:
    """Parameters of the paper's game (section II).

    target_radius   r_T   > 0   radius of the target disc
    sensing_radius  rho_A > 0   the intruders' sensing radius
    tsr_width       rho_T > 0   width of the Target Sensing Region annulus
    speed_ratio     nu in (0,1) intruder speed (the defender's speed is 1)

    Assumption (2) of the paper, ``(1 + 2 nu / (1 - nu^2)) rho_A <= rho_T`` and
    ``nu r_T <= rho_T``, is checked unless ``check_assumption=False``. The limits of double
    precision (`tdsim.model.numeric_limits`: the scale, rho_A / (r_T + rho_T), nu) are always checked.
    """

    target_radius: float
    sensing_radius: float
    tsr_width: float
    speed_ratio: float
    check_assumption: bool = field(default=True, compare=False, repr=False)

    def __post_init__(self) -> None:
        for name in FIELDS:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParameterError(f"{name}={value!r}: must be a real number")
            if not math.isfinite(value):
                raise ParameterError(f"{name}={value!r}: must be finite")
            object.__setattr__(self, name, float(value))
        for name in ("target_radius", "sensing_radius", "tsr_width"):
            value = getattr(self, name)
            if value <= 0.0:
                raise ParameterError(f"{name}={value!r}: must be > 0")
        nu = self.speed_ratio
        if not 0.0 < nu < 1.0:
            raise ParameterError(f"speed_ratio={nu!r}: must satisfy 0 < speed_ratio < 1 (the defender is faster)")
        problems = scale_problems(self.target_radius, self.sensing_radius, self.tsr_width, nu)
        if problems:  # what double precision cannot resolve: refused with or without the paper's assumptions
            raise ParameterError("; ".join(problems))
        if self.check_assumption:
            need = (1.0 + 2.0 * nu / (1.0 - nu * nu)) * self.sensing_radius
            if need > self.tsr_width * (1.0 + 1e-12):
                raise ParameterError(
                    f"tsr_width={self.tsr_width!r}: Assumption (2a) of the paper requires "
                    f"(1 + 2*nu/(1-nu^2)) * sensing_radius <= tsr_width, i.e. tsr_width >= "
                    f"{need:.6g} for sensing_radius={self.sensing_radius!r}, speed_ratio={nu!r} "
                    "(pass check_assumption=False to waive)"
                )
            if nu * self.target_radius > self.tsr_width * (1.0 + 1e-12):
                raise ParameterError(
                    f"tsr_width={self.tsr_width!r}: Assumption (2b) of the paper requires "
                    f"speed_ratio * target_radius <= tsr_width, i.e. tsr_width >= "
                    f"{nu * self.target_radius:.6g} for target_radius={self.target_radius!r}, "
                    f"speed_ratio={nu!r} (pass check_assumption=False to waive)"
                )
            problem = margin_2b_problem(self)
            if problem:
                raise ParameterError(problem)

    # --- Apollonius coefficients (Eq. 3) -------------------------------------------------
    @property
    def alpha(self) -> float:
        """alpha = 1 / (1 - nu^2)."""
        return 1.0 / (1.0 - self.speed_ratio**2)

    @property
    def gamma(self) -> float:
        """gamma = nu * alpha (Apollonius radius per unit separation)."""
        return self.speed_ratio * self.alpha

    @property
    def beta(self) -> float:
        """beta = nu * gamma = nu^2 / (1 - nu^2)."""
        return self.speed_ratio * self.gamma

    # --- radii ---------------------------------------------------------------------------
    @property
    def spawn_radius(self) -> float:
        """r_T + rho_T: intruders appear on this circle (the TSR boundary)."""
        return self.target_radius + self.tsr_width

    @property
    def capture_radius(self) -> float:
        """r_T + 2 gamma rho_A: the capture circle of every surface engagement."""
        return self.target_radius + 2.0 * self.gamma * self.sensing_radius

    @property
    def guaranteed_radius(self) -> float:
        """rho_T / nu - r_T: the paper's Lemma-2 radius (may be <= 0: then only the centre)."""
        return self.tsr_width / self.speed_ratio - self.target_radius

    @property
    def surface_radial_range(self) -> tuple[float, float]:
        """Intruder radii at which an engagement-surface point exists (Eq. 4 with 0<=sin^2<=1).

        [r_T + (gamma - beta) rho_A, r_T + (gamma + beta) rho_A]
        """
        a = self.sensing_radius
        return (
            self.target_radius + (self.gamma - self.beta) * a,
            self.target_radius + (self.gamma + self.beta) * a,
        )

    @property
    def breach_time(self) -> float:
        """rho_T / nu: time an unengaged intruder needs from the spawn circle to the target."""
        return self.tsr_width / self.speed_ratio

    def as_dict(self) -> dict[str, float]:
        """The four defining fields (for records and metadata)."""
        return {name: getattr(self, name) for name in FIELDS}


MARGIN_FACTOR = 10.0
"""Assumption (2b) must hold with this many times the solver's resolution to spare."""


def resolved_margin(params: GameParams) -> float:
    """The least guaranteed radius rho_T / nu - r_T (Assumption (2b)'s margin; at the defender's speed 1
    also a time) whose captures the solver resolves.

    A defender holding at the centre meets a fresh intruder at its best engagement (offset pi, the
    surface point r_T - rho_A / (1 + nu) from the centre, reached after tau = rho_T / nu - rho_A / (1 + nu))
    with slack tau - |x_eng| = rho_T / nu - r_T: exactly the guaranteed radius. At a margin of zero
    every such capture is a tie decided by rounding; below the certified search's resolution
    (lipschitz * SEARCH_RESOLUTION / 2, `tdsim.model.solver.search`) or the rounding of tau (16 ulps of
    rho_T / nu) it may be missed. So the margin must be `MARGIN_FACTOR` times the larger of the two.
    """
    from tdsim.model import surface  # here: surface imports this module

    lipschitz = surface.lipschitz(params)
    return MARGIN_FACTOR * max(lipschitz * SEARCH_RESOLUTION / 2.0, NOISE_ULPS * EPS * params.breach_time)


def margin_2b_problem(params: GameParams) -> str | None:
    """The message when Assumption (2b) holds (to rounding) with a margin the solver does not resolve."""
    nu, r_t, rho = params.speed_ratio, params.target_radius, params.tsr_width
    margin = rho / nu - r_t
    need = resolved_margin(params)
    if margin >= need:
        return None
    return (
        f"tsr_width={rho!r}: Assumption (2b) of the paper, speed_ratio * target_radius <= tsr_width, needs "
        f"a margin the solver resolves: tsr_width / speed_ratio - target_radius (the guaranteed radius) = "
        f"{margin:.3g} is below {need:.3g}, i.e. tsr_width >= {nu * (r_t + need)!r} for "
        f"target_radius={r_t!r}, speed_ratio={nu!r}: at a smaller margin a defender at the centre meets a "
        "fresh intruder with a slack below the solver's resolution and rounding decides its captures "
        "(pass check_assumption=False to waive)"
    )


def least_tsr_width(target_radius: float, sensing_radius: float, speed_ratio: float) -> float:
    """The least rho_T that `GameParams` accepts (Assumption (2a), and (2b) with its resolved margin)."""
    nu = speed_ratio
    need_2a = (1.0 + 2.0 * nu / (1.0 - nu * nu)) * sensing_radius
    probe = GameParams(target_radius, sensing_radius, max(need_2a, nu * target_radius) * 2.0, nu, False)
    return max(need_2a, nu * (target_radius + resolved_margin(probe)) * (1.0 + 4.0 * EPS))


PAPER_PARAMS = GameParams(target_radius=4.0, sensing_radius=1.0, tsr_width=5.0, speed_ratio=0.75)
"""The parameters of the paper's section VI."""
