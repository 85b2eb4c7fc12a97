"""Bit-exactness harness for refactors of the engagement solver: repr() of every output, one line per call.

Records earliest_engagement (plain, with_infimum, a 64-sided planner), eq8_engagement,
first_intruder_engagement, is_capturable_safe, infimum_tau, the reach quartic and the
geometry closed forms of the surface on N configurations per parameter set (PAPER_PARAMS
and three others; defenders at random in the TSR, on the capture circle, at the centre, on
the intruder's radial line, near the intruder). Run it at the starting commit and after each
step, then compare the files (``cmp``): a refactor that keeps results keeps them to the bit.

    python -m tests.support.solver_outputs OUT.txt [N_PER_PARAMS=1500]
"""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable

import numpy as np

from tdsim.model import engagement as eng
from tdsim.model import geometry as geo
from tdsim.model import surface
from tdsim.model.params import PAPER_PARAMS, GameParams

PARAMS = [
    PAPER_PARAMS,
    # on Assumption (2b)'s edge (zero margin), which GameParams refuses unless waived
    GameParams(target_radius=3.0, sensing_radius=0.125, tsr_width=0.9375, speed_ratio=0.3125, check_assumption=False),
    GameParams(target_radius=5.0, sensing_radius=1.0, tsr_width=12.0, speed_ratio=0.8),
    GameParams(target_radius=2.0, sensing_radius=0.5, tsr_width=4.0, speed_ratio=0.5),
]


def r(x: object) -> str:
    """repr of every float (full precision), recursively through tuples, lists, arrays, plans and legs."""
    if x is None:
        return "None"
    if isinstance(x, float):
        return repr(x)
    if isinstance(x, eng.Leg):  # before tuples: a Leg is a named tuple (same text as when it was a dataclass)
        return "L(" + ",".join(r(getattr(x, f)) for f in eng.Leg._fields) + ")"
    if isinstance(x, (tuple, list)):
        return "(" + ",".join(r(v) for v in x) + ")"
    if isinstance(x, np.ndarray):
        return "arr(" + ",".join(repr(float(v)) for v in x.ravel()) + ")"
    if isinstance(x, eng.Engagement):
        return "E(" + ",".join(f"{f}={r(getattr(x, f))}" for f in eng.Engagement.__dataclass_fields__) + ")"
    return repr(x)


def slope(p: GameParams, phi: object) -> object:
    """d r'/d phi (`surface.radius_and_slope`)."""
    return surface.radius_and_slope(*surface.shape_terms(p), phi)[1]  # type: ignore[type-var]


def call(fn: Callable[..., object], *a: object, **k: object) -> str:
    try:
        return r(fn(*a, **k))
    except Exception as exc:
        return f"EXC {type(exc).__name__}: {exc}"


def configs(p: GameParams, n: int, seed: int) -> list[tuple[tuple[float, float], tuple[float, float], str]]:
    rng = np.random.default_rng(seed)
    lo, _ = p.surface_radial_range
    rs = p.spawn_radius
    out = []
    for i in range(n):
        th_a = rng.uniform(-math.pi, math.pi)
        r_a = rng.uniform(max(lo * 0.95, 1e-3), rs)
        xa = (r_a * math.cos(th_a), r_a * math.sin(th_a))
        kind = i % 6
        if kind == 0:  # random in the TSR disc
            rd, thd = rng.uniform(0.0, rs), rng.uniform(-math.pi, math.pi)
            tag = "random"
        elif kind == 1:  # capture circle
            rd, thd = p.capture_radius, rng.uniform(-math.pi, math.pi)
            tag = "capture-circle"
        elif kind == 2:  # centre
            rd, thd = 0.0, 0.0
            tag = "centre"
        elif kind == 3:  # on the intruder's radial line, inside
            rd, thd = rng.uniform(0.0, r_a), th_a
            tag = "radial-in"
        elif kind == 4:  # on the intruder's radial line, beyond or opposite
            rd, thd = rng.uniform(0.0, rs), th_a + (math.pi if rng.random() < 0.5 else 0.0)
            tag = "radial-any"
        else:  # near the intruder (near / inside the sensing disc)
            d = rng.uniform(0.5, 3.0) * p.sensing_radius
            psi = rng.uniform(-math.pi, math.pi)
            xd = (xa[0] + d * math.cos(psi), xa[1] + d * math.sin(psi))
            out.append((xd, xa, "near"))
            continue
        xd = (rd * math.cos(thd), rd * math.sin(thd))
        out.append((xd, xa, tag))
    # exact radial line with integer-ish coordinates
    for i in range(max(1, n // 50)):
        ra = lo + (rs - lo) * (i + 0.5) / max(1, n // 50)
        out.append(((0.5 * ra, 0.0), (ra, 0.0), "axis"))
        out.append(((-ra, 0.0), (ra, 0.0), "axis-opp"))
    return out


def main() -> None:
    path = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 1500
    lines: list[str] = []
    count = 0
    t0 = time.perf_counter()
    other_cfg = eng.PlannerConfig(detour_sides=64, detour_margin=1e-4)
    for pi, p in enumerate(PARAMS):
        phis = np.linspace(-math.pi, math.pi, 257)
        lines.append(f"P{pi} surface_radius {call(geo.surface_radius, p, phis)}")
        lines.append(f"P{pi} surface_radius_dphi {call(slope, p, phis)}")
        lines.append(f"P{pi} surface_tau {call(geo.surface_tau, p, p.spawn_radius, phis)}")
        lines.append(f"P{pi} total_time_is_monotone {call(eng.total_time_is_monotone, p)}")
        count += 4
        for ph in phis[::8]:
            ph = float(ph)
            lines.append(f"P{pi} surf {ph!r} {call(geo.surface_radius, p, ph)} {call(slope, p, ph)}")
            lines.append(f"P{pi} spt {ph!r} {call(geo.surface_point, p, (p.spawn_radius, 0.3), ph)}")
            lines.append(f"P{pi} seo {ph!r} {call(geo.surface_engagement_outcome, p, ph)}")
            count += 4
        for j, (xd, xa, tag) in enumerate(configs(p, n, 1000 + pi)):
            key = f"P{pi} #{j} {tag} {xd!r} {xa!r}"
            lines.append(f"{key} earliest {call(eng.earliest_engagement, p, xd, xa)}")
            lines.append(f"{key} earliest_inf {call(eng.earliest_engagement, p, xd, xa, with_infimum=True)}")
            lines.append(f"{key} eq8 {call(eng.eq8_engagement, p, xd, xa)}")
            lines.append(f"{key} capsafe {call(eng.is_capturable_safe, p, xd, xa)}")
            lines.append(f"{key} quartic {call(geo.reach_quartic, p, math.hypot(*xa), xd)}")
            count += 5
            if j % 3 == 0:
                lines.append(f"{key} first {call(eng.first_intruder_engagement, p, xd, xa)}")
                lines.append(f"{key} cfg64 {call(eng.earliest_engagement, p, xd, xa, config=other_cfg)}")
                lines.append(f"{key} infimum {call(eng.infimum_tau, p, xd, xa)}")
                lines.append(f"{key} is_capturable {call(geo.is_capturable, p, xd, xa)}")
                count += 4
            if j % 10 == 0:
                lines.append(f"{key} theta_max {call(geo.max_angular_separation, p, math.hypot(*xd), math.hypot(*xa))}")
                count += 1
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print(f"{count} calls recorded in {time.perf_counter() - t0:.1f} s -> {path}")


if __name__ == "__main__":
    main()
