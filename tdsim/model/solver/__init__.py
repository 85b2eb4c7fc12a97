"""The engagement solver, written once in kernel form: numba compiles it; ``TDSIM_KERNELS=python`` runs
the same functions interpreted (`tdsim.model.jit.kernel`).

Read in this order: `formulas` (the surface radius, tau and the relative-leg time), `game` (one game's
constants as one array), `pieces` (tau minus a reach time, per function code), `search` (the certified
search for the first feasible offset, polished by `brent`), `layout` (visible offsets and the detours'
pieces), `quartic` (Eq. (8): the reach quartic's real roots, by `lapack`, and the sign walk between
them), `solve` (one kernel per solve: the reach test, the quartic, both branches, the sensing-safe
search) and `plan` (the executed plan's waypoints and ground legs, one kernel call per plan).
`elliptic` is the infimum's elliptic integral. `tdsim.model.engagement` is the
public API.
"""
