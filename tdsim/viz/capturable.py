"""Omega_cap as Eq. (7)'s interval against the solvers' own capturability.

Eq. (7) describes the capturable set as an interval of intruder angles, |theta_A - theta_D| <=
theta_max(r_D, r_A) (`geometry.is_capturable`; theta_max from Eq. 6's straight-line reach). The
engine decides with solvers instead: the Eq. (8) reach (`engagement.eq8_engagement`, not None) and
the sensing-safe planner (`engagement.is_capturable_safe`). `capturability_grid` evaluates all
three on a polar grid of intruder positions over the TSR for one defender position, and
`fig_capturable_disagreement` draws where they disagree, one panel per defender radius.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from tdsim.model import engagement as eng
from tdsim.model import geometry as geo
from tdsim.model.params import GameParams
from tdsim.viz.style import _new_figure, _save


def capturability_grid(
    p: GameParams, r_defender: float, n_radii: int = 40, n_angles: int = 90
) -> dict[str, np.ndarray]:
    """Intruder radii and angles (the defender at angle 0), and boolean maps ``interval``, ``eq8``, ``safe``.

    Radii run over the open TSR (r_T, r_T + rho_T], angles over [0, pi] (the maps are symmetric).
    ``interval`` is Eq. (7) with theta_max computed once per radius, exactly as
    `geometry.is_capturable` does it.
    """
    radii = np.linspace(p.target_radius, p.spawn_radius, n_radii + 1)[1:]
    angles = np.linspace(0.0, math.pi, n_angles)
    xd = (float(r_defender), 0.0)
    interval = np.zeros((n_radii, n_angles), dtype=bool)
    eq8 = np.zeros_like(interval)
    safe = np.zeros_like(interval)
    for i, r in enumerate(radii):
        tm = geo.max_angular_separation(p, float(r_defender), float(r))
        for j, a in enumerate(angles):
            xa = (float(r * math.cos(a)), float(r * math.sin(a)))
            interval[i, j] = tm is not None and (r_defender == 0.0 or a <= tm)
            eq8[i, j] = eng.eq8_engagement(p, xd, xa) is not None
            safe[i, j] = eng.is_capturable_safe(p, xd, xa)
    return {"radii": radii, "angles": angles, "interval": interval, "eq8": eq8, "safe": safe}


def disagreement_counts(grid: dict[str, np.ndarray]) -> dict[str, int]:
    """Cells where Eq. (7)'s interval says capturable and a solver does not, and the reverse."""
    i, e, s = grid["interval"], grid["eq8"], grid["safe"]
    return {
        "cells": int(i.size),
        "interval": int(i.sum()),
        "interval_not_eq8": int((i & ~e).sum()),
        "eq8_not_interval": int((e & ~i).sum()),
        "interval_not_safe": int((i & ~s).sum()),
        "safe_not_interval": int((s & ~i).sum()),
    }


def fig_capturable_disagreement(
    p: GameParams, dest: str | Path, n_radii: int = 40, n_angles: int = 90
) -> tuple[list[Path], dict[str, dict[str, int]]]:
    """One panel per defender radius (capture circle, guaranteed radius, centre); returns the files and counts."""
    cases = [
        ("capture circle", p.capture_radius),
        ("guaranteed radius", max(p.guaranteed_radius, 0.0)),
        ("centre", 0.0),
    ]
    fig = _new_figure(13, 4.6)
    axes = [fig.add_subplot(1, 3, k + 1, projection="polar") for k in range(3)]
    counts: dict[str, dict[str, int]] = {}
    for ax, (name, r_d) in zip(axes, cases, strict=True):
        g = capturability_grid(p, r_d, n_radii, n_angles)
        counts[name] = disagreement_counts(g)
        code = np.zeros(g["interval"].shape)  # 0 none, 1 all agree capturable, 2 interval only, 3 solver only
        code[g["interval"] & g["eq8"] & g["safe"]] = 1
        code[g["interval"] & ~(g["eq8"] & g["safe"])] = 2
        code[~g["interval"] & (g["eq8"] | g["safe"])] = 3
        th, rr = np.meshgrid(g["angles"], g["radii"])
        for sign in (1.0, -1.0):
            ax.scatter(sign * th, rr, c=code, cmap="viridis", vmin=0, vmax=3, s=4, marker="s")
        ax.set_ylim(0, p.spawn_radius)
        ax.set_title(f"defender at r = {r_d:.3g} ({name})", fontsize=9)
    fig.suptitle("Omega_cap: Eq. (7) interval vs solvers (1 all capturable, 2 interval only, 3 a solver only)")
    return _save(fig, dest, "omega_cap_disagreement"), counts
