"""The engagement solver, written once in kernel form (numba compiles it; ``TDSIM_KERNELS=python`` runs
the same functions interpreted, see `tdsim.model.jit.kernel`).

Read in this order: `formulas` (the surface radius, tau and the relative-leg time), `game` (one game's
constants as one array), `pieces` (tau minus a reach time, per piece code), `search` (the certified
search for the first feasible offset, Brent-polished), `layout` (visible offsets and the polygon
detour's pieces), `quartic` (Eq. (8): the reach quartic's real roots and the sign walk between them),
`solve` (one kernel per solve: reach test, quartic, both branches, the sensing-safe search) and
`plan` (the executed plan's waypoints and ground legs). `tdsim.model.engagement` is the public API.
"""
