"""Paper Figs. 2 and 3 from the model's closed forms (no result tables).

Fig. 2: the engagement surface of an intruder arriving on the TSR boundary, with one
example engagement. Fig. 3: the capturable set Omega_cap of a defender on the capture
circle and the capturable arcs of the orbits r_T + rho_T - i T nu.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from tdsim.model import geometry as geo
from tdsim.model.params import GameParams
from tdsim.viz.arena import _draw_arena
from tdsim.viz.style import DEFENDER_COLOUR, _new_figure, _save


def _orbit_count(p: GameParams, period: float) -> int:
    x = p.tsr_width / (period * p.speed_ratio)
    return max(1, math.ceil(x - 1e-9 * max(1.0, x)))


def theta_max_profile(p: GameParams, r_defender: float, radii: np.ndarray) -> np.ndarray:
    """theta_max(r_defender, r) over intruder radii (NaN where nothing is capturable)."""
    vals = [geo.max_angular_separation(p, r_defender, float(r)) for r in radii]
    return np.array([np.nan if v is None else v for v in vals], dtype=float)


_ARC_POINTS = 120


def _capturable_polygons(radii: np.ndarray, tm: np.ndarray, n_arc: int = _ARC_POINTS) -> list[np.ndarray]:
    """Outlines of {(r, theta): |theta| <= tm(r)}, one polygon per run of finite tm.

    In polar coordinates the set lies between theta = -tm(r) and +tm(r); its outline is
    the upper curve outwards, the outer arc, the lower curve inwards and the inner arc.
    """
    polys = []
    fin = np.isfinite(tm)
    i, n = 0, len(radii)
    while i < n:
        if not fin[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and fin[j + 1]:
            j += 1
        r, t = radii[i : j + 1], tm[i : j + 1]
        outer = np.linspace(t[-1], -t[-1], n_arc)
        inner = np.linspace(-t[0], t[0], n_arc)
        xs = np.concatenate([r * np.cos(t), r[-1] * np.cos(outer), r[::-1] * np.cos(-t[::-1]), r[0] * np.cos(inner)])
        ys = np.concatenate([r * np.sin(t), r[-1] * np.sin(outer), r[::-1] * np.sin(-t[::-1]), r[0] * np.sin(inner)])
        polys.append(np.column_stack([xs, ys]))
        i = j + 1
    return polys


def fig_geometry(
    params: GameParams,
    dest: str | Path,
    *,
    period: float = 2.0,
    intruder_angle: float = math.pi / 2,
    example_phi: float = 0.6 * math.pi,
    n_radii: int = 240,
) -> list[Path]:
    """Fig. 2 (engagement surface) and Fig. 3 (Omega_cap with the orbits' capturable arcs).

    Fig. 2: the engagement surface of an intruder that just arrived on the TSR
    boundary at ``intruder_angle`` (both branches, `tdsim.model.geometry.surface_point` over
    phi), with one example engagement at offset ``example_phi``: the intruder's
    sensing circle, the defender's engagement point, the Apollonius circle tangent to
    the target and the capture point on the capture circle.
    Fig. 3: Omega_cap for a defender on the capture circle at angle 0
    (`tdsim.model.geometry.max_angular_separation`, the paper's straight-reach Eq. 6-8) over
    ``n_radii`` intruder radii, and the capturable arcs of the orbits
    r_T + rho_T - i T nu, i = 0..k-1, for arrival period ``period``.
    """
    written = _fig_surface(params, dest, intruder_angle, example_phi)
    written += _fig_capturable(params, dest, period, n_radii)
    return written


def _fig_surface(p: GameParams, dest: str | Path, theta_a: float, example_phi: float) -> list[Path]:
    rs = p.spawn_radius
    xa0 = (rs * math.cos(theta_a), rs * math.sin(theta_a))
    lo, hi = p.surface_radial_range
    phi_min = 0.0 if rs >= hi else geo.surface_phi(p, rs)
    fig = _new_figure(13.6, 5.9)
    ax_full, ax_zoom = fig.subplots(1, 2)
    branches = []
    for sign in (1.0, -1.0):
        phis = sign * np.linspace(phi_min, math.pi, 400)
        pts = [geo.surface_point(p, xa0, float(f))[2] for f in phis]
        branches.append(np.array(pts))
    ex_tau, ex_xa, ex_xd = geo.surface_point(p, xa0, example_phi)
    cx, cy, rc = geo.apollonius_circle(p, ex_xa, ex_xd)
    xp = geo.capture_point(p, ex_xa, ex_xd)
    u = (math.cos(theta_a), math.sin(theta_a))
    for ax, zoom in ((ax_full, False), (ax_zoom, True)):
        handles = _draw_arena(ax, p)
        ax.plot(
            [xa0[0], p.target_radius * u[0]],
            [xa0[1], p.target_radius * u[1]],
            color="#b03030",
            ls=(0, (4, 3)),
            lw=1.0,
            zorder=3,
        )
        ax.plot(
            [lo * u[0], hi * u[0]],
            [lo * u[1], hi * u[1]],
            color="#b03030",
            lw=3.0,
            alpha=0.5,
            solid_capstyle="butt",
            zorder=3,
        )
        ax.plot(*branches[0].T, color="#00b4c8", lw=2.2, zorder=5)
        ax.plot(*branches[1].T, color="#007f8f", lw=2.2, ls="--", zorder=5)
        ax.plot([xa0[0]], [xa0[1]], marker="o", color="#d62728", ms=7, mec="k", zorder=7)
        ax.add_patch(
            Circle(
                ex_xa,
                p.sensing_radius,
                facecolor="none",
                edgecolor="#d62728",
                ls=":",
                lw=1.2,
                zorder=6,
            )
        )
        ax.add_patch(
            Circle(
                (cx, cy),
                rc,
                facecolor=(0.48, 0.31, 0.78, 0.12),
                edgecolor="#7b4fc8",
                lw=1.4,
                zorder=4,
            )
        )
        ax.plot([ex_xa[0]], [ex_xa[1]], marker="o", color="#d62728", ms=5, zorder=7)
        ax.plot([ex_xd[0]], [ex_xd[1]], marker="D", color=DEFENDER_COLOUR, mec="k", ms=6, zorder=7)
        ax.plot([xp[0]], [xp[1]], marker="x", color="k", ms=8, mew=2, zorder=7)
        ax.plot([ex_xd[0], xp[0]], [ex_xd[1], xp[1]], color=DEFENDER_COLOUR, lw=1.0, zorder=6)
        ax.plot([ex_xa[0], xp[0]], [ex_xa[1], xp[1]], color="#d62728", lw=1.0, zorder=6)
        if zoom:
            allp = np.vstack([*branches, np.array([ex_xa, ex_xd, xp])])
            cxm, cym = 0.5 * (allp.min(axis=0) + allp.max(axis=0))
            half = 0.62 * max(np.ptp(allp[:, 0]), np.ptp(allp[:, 1])) + 0.3 * p.sensing_radius
            ax.set_xlim(cxm - half, cxm + half)
            ax.set_ylim(cym - half, cym + half)
            ax.set_title(
                f"zoom: example engagement at φ = {example_phi / math.pi:.2g}π (τ = {ex_tau:.2f})",
                fontsize=10,
            )
            handles += [
                Line2D([], [], color="#00b4c8", lw=2.2, label="engagement surface, φ > 0"),
                Line2D([], [], color="#007f8f", lw=2.2, ls="--", label="engagement surface, φ < 0"),
                Line2D([], [], color="#b03030", lw=3.0, alpha=0.5, label="intruder radii at engagement"),
                Line2D(
                    [],
                    [],
                    marker="o",
                    color="#d62728",
                    ls="none",
                    mec="k",
                    label="intruder (arrival, at τ)",
                ),
                Line2D([], [], color="#d62728", ls=":", label="intruder sensing circle at τ"),
                Line2D(
                    [],
                    [],
                    marker="D",
                    color=DEFENDER_COLOUR,
                    mec="k",
                    ls="none",
                    label="defender engagement point",
                ),
                Line2D([], [], color="#7b4fc8", lw=1.2, label="Apollonius circle (tangent to target)"),
                Line2D([], [], marker="x", color="k", mew=2, ls="none", label="capture point"),
            ]
            fig.legend(handles=handles, fontsize=8, loc="outside right center")
        else:
            lim = 1.08 * rs
            ax.set_xlim(-lim, lim)
            ax.set_ylim(-lim, lim)
            ax.set_title("engagement surface of an intruder arriving on the TSR boundary", fontsize=10)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    fig.suptitle(
        f"Engagement surface (Eq. 4): r_T = {p.target_radius:g}, ρ_A = {p.sensing_radius:g}, "
        f"ρ_T = {p.tsr_width:g}, ν = {p.speed_ratio:g}",
        fontsize=11,
    )
    return _save(fig, dest, "fig2_engagement_surface")


def _fig_capturable(p: GameParams, dest: str | Path, period: float, n_radii: int) -> list[Path]:
    rs, rd = p.spawn_radius, p.capture_radius
    lo, _ = p.surface_radial_range
    radii = np.linspace(lo, rs, n_radii)
    tm = theta_max_profile(p, rd, radii)
    fig = _new_figure(9.4, 7.0)
    ax = fig.add_subplot()
    handles = _draw_arena(ax, p)
    ok = np.isfinite(tm)
    if ok.any():
        for poly in _capturable_polygons(radii, tm):
            ax.fill(poly[:, 0], poly[:, 1], facecolor="#9ecae1", edgecolor="none", zorder=2)
            ax.plot(poly[-_ARC_POINTS:, 0], poly[-_ARC_POINTS:, 1], color="#1f77b4", lw=1.0, zorder=3)
        edge = np.where(tm < math.pi - 1e-9, tm, np.nan)  # the set's angular boundary
        for sgn in (1.0, -1.0):
            ax.plot(radii * np.cos(sgn * edge), radii * np.sin(sgn * edge), color="#1f77b4", lw=1.0, zorder=3)
        handles.append(Line2D([], [], marker="s", ls="none", ms=10, mfc="#9ecae1", mec="#1f77b4", label="Ω_cap"))
    k = _orbit_count(p, period)
    orbit_r = [rs - i * period * p.speed_ratio for i in range(k)]
    circ = np.linspace(0.0, 2.0 * math.pi, 400)
    n_arcs = 0
    for i, r in enumerate(orbit_r, start=1):
        ax.plot(r * np.cos(circ), r * np.sin(circ), color="0.35", lw=0.8, ls=(0, (2, 2)), zorder=3)
        t = geo.max_angular_separation(p, rd, r)
        lab_th = -0.5 * math.pi + 0.12 * (i - 1)
        if t is not None and t > 0.0:
            a = np.linspace(-t, t, 200)
            ax.plot(
                r * np.cos(a),
                r * np.sin(a),
                color="#0b2fa0",
                lw=3.2,
                zorder=5,
                solid_capstyle="butt",
            )
            n_arcs += 1
            lab_th = min(t + 0.12, 0.8 * math.pi)  # saturated arcs: label at 144 degrees
            ax.text(
                r * math.cos(lab_th),
                r * math.sin(lab_th),
                f"$o_{{{i}}}$ {math.degrees(t):.0f}°",
                fontsize=8,
                ha="center",
                va="center",
                color="#0b2fa0",
                zorder=8,
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.7},
            )
        else:
            ax.text(
                r * math.cos(lab_th),
                r * math.sin(lab_th),
                f"$o_{{{i}}}$",
                fontsize=8,
                ha="center",
                va="center",
                color="0.3",
                zorder=8,
                bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.7},
            )
    handles.append(Line2D([], [], color="0.35", lw=0.8, ls=(0, (2, 2)), label=f"orbits $o_i$ (T = {period:g})"))
    if n_arcs:
        handles.append(Line2D([], [], color="#0b2fa0", lw=3.2, label="capturable arcs (±θ_max)"))
    ax.plot([rd], [0.0], marker="o", color="#1010ff", mec="k", ms=8, zorder=9)
    handles.append(Line2D([], [], marker="o", color="#1010ff", mec="k", ls="none", label="defender"))
    lim = 1.06 * rs
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    fig.legend(handles=handles, fontsize=8.5, loc="outside right center")
    ax.set_title(
        f"Capturable set Ω_cap of a defender on the capture circle (r = {rd:.3g}, θ_D = 0)\n"
        f"straight reach (Eq. 6-8); orbits r_T + ρ_T − iTν for T = {period:g}, k = {k}",
        fontsize=10,
    )
    return _save(fig, dest, "fig3_capturable_set")
