"""One flat float64 buffer holding every constant the compiled right-hand side reads.

Why a flat buffer and not a tuple of arrays: every array a compiled function binds (an
argument, an inlined callee's parameter, an attribute read) costs an atomic reference-count
update in numba's runtime. With the constants as a NamedTuple of ~50 arrays this was measured
(gdb breakpoint counts on ``NRT_incref``/``NRT_decref``) at ~1,200-2,000 atomic updates per
evaluation, about half of the run time; numba's dispatcher also types and unboxes every
member on each call from Python. One buffer costs one update per binding and one unboxing.

Layout: slots ``0 .. len(SCALARS)-1`` hold the scalars (integers stored as floats), the next
``len(ARRAYS)`` slots the offset of each array, then the arrays themselves, C-ordered. Compiled
code reads a scalar as ``c[RHO]`` and an array element as ``c[int(c[O_P]) + 3 * k + a]``; the
shapes are in :class:`constants.ModelConstants` and the docstrings of each term.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SCALARS", "ARRAYS", "pack", "viscous_table", "gust_table"]

SCALARS = ("variant", "N", "n_v", "n_f", "n_t", "rho", "g", "m", "V", "k21", "etaCDC",
           "fin_lift", "fin_x1", "fin_s1", "lift_ratio", "fin_area", "CDF0", "hf0", "hf1",
           "axial_H", "dCL_ddelta", "dCD_flap", "qs_tol", "qs_maxiter", "n_g")
ARRAYS = ("enabled", "S0", "J0", "P", "J1", "E", "H0", "C", "G", "M33", "K", "M_rr", "M_rq",
          "M_qq", "M_rs", "M_qs", "M_ss", "I_AS", "vtab", "nF", "rc4", "psic4", "dpsic4", "I_F",
          "I_HF", "mix", "rd", "psid", "rT", "psiT", "gtab")

# Slot numbers, one module constant per name (numba freezes them into the compiled code).
# tests/model/test_dynamics.py checks that they match SCALARS and ARRAYS.
(VARIANT, N_MODES, N_V, N_F, N_T, RHO, GRAV, MASS, VOL, K21, ETACDC, FIN_LIFT, FIN_X1, FIN_S1,
 LIFT_RATIO, FIN_AREA, CDF0, HF0, HF1, AXIAL_H, DCL_DDELTA, DCD_FLAP, QS_TOL,
 QS_MAXITER, N_G) = range(25)
(O_ENABLED, O_S0, O_J0, O_P, O_J1, O_E, O_H0, O_C, O_G, O_M33, O_K, O_M_RR, O_M_RQ, O_M_QQ,
 O_M_RS, O_M_QS, O_M_SS, O_I_AS, O_VTAB, O_NF, O_RC4, O_PSIC4, O_DPSIC4, O_I_F, O_I_HF, O_MIX,
 O_RD, O_PSID, O_RT, O_PSIT, O_GTAB) = range(25, 25 + 31)
N_HEADER = len(SCALARS) + len(ARRAYS)


def viscous_table(f: dict) -> np.ndarray:
    """Per-station rows for the hull viscous term (Eq. 21), (n_v, 3 + 2N), one contiguous row
    per station (measured: the loop runs ~1.5x faster than over separate arrays)::

        [x, rho (k2 - k1) dS/deps w, rho eta C_DC R w, psi_1..psi_N, dpsi_1/dx..dpsi_N/dx]

    (w the quadrature weight)."""
    return np.column_stack([f["xv"], f["rho"] * f["k21"] * f["dSv"] * f["wv"],
                            f["rho"] * f["etaCDC"] * f["Rv"] * f["wv"],
                            np.asarray(f["psiv"]).T, np.asarray(f["dpsiv"]).T])


def gust_table(f: dict) -> np.ndarray:
    """Per-station rows for the gust strip term (:mod:`forces.gust_strip`) at the strip
    stations ahead of eps_V, (n_g, 2 + N)::

        [x, rho (k2 - k1) dS/deps w, psi_1..psi_N]

    (w the quadrature weight; the same coefficient as the second column of
    :func:`viscous_table`, whose rows serve the stations from eps_V aft)."""
    return np.column_stack([f["xg"], f["rho"] * f["k21"] * f["dSg"] * f["wg"],
                            np.asarray(f["psig"]).T]).reshape(np.shape(f["xg"])[0], -1)


def pack(fields: dict) -> np.ndarray:
    """The buffer for the named scalars and arrays (``fields`` holds every name of SCALARS
    and ARRAYS, except ``vtab`` and ``gtab``, derived here from the viscous-station and
    strip-station fields, and ``n_v``, ``n_f``, ``n_t``, ``n_g``, read off the arrays when
    omitted)."""
    f = dict(fields)
    f.setdefault("n_v", np.shape(f["xv"])[0])
    f.setdefault("n_f", np.shape(f["nF"])[0])
    f.setdefault("n_t", np.shape(f["rT"])[0])
    f.setdefault("n_g", np.shape(f["xg"])[0])
    f.setdefault("vtab", viscous_table(f))
    f.setdefault("gtab", gust_table(f))
    arrays = [np.ascontiguousarray(f[a], dtype=float).ravel() for a in ARRAYS]
    header = np.empty(N_HEADER)
    header[:len(SCALARS)] = [float(f[s]) for s in SCALARS]
    offsets = N_HEADER + np.concatenate([[0], np.cumsum([a.size for a in arrays])[:-1]])
    header[len(SCALARS):] = offsets
    out = np.concatenate([header, *arrays])
    if not np.isfinite(out).all():
        bad = [a for a, v in zip(ARRAYS, arrays, strict=True) if not np.isfinite(v).all()]
        bad += [s for s in SCALARS if not np.isfinite(float(f[s]))]
        raise ValueError(f"model constants are not finite: {', '.join(bad)}")
    return out
