"""Compiled per-step work of the environment core (:mod:`airship_gym.envs.core`).

Two calls per environment step, over the rows selected by ``mask``:

* :func:`advance` (and :func:`advance_parallel`, a ``prange`` over the airships): action ->
  actuator command -> first-order lag and rate limit -> physics input -> one control step of
  the simulator's compiled RK4 loop (``sim._substeps``, the one right-hand side);
* :func:`measure`: flight quantities, bending loads at the load stations, tracking errors,
  reward terms and the float32 observation.

Python does the rest (wind models, which are stateful objects; termination reasons; info).
Moving this out of NumPy took the single environment's overhead above the physics from
~900 us to a few tens of us per step (measured with ``scripts/benchmark.py``).
The formulas are the ones documented in :mod:`airship_gym.envs.core`.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from airship_gym._jit import njit
from airship_gym.model.dynamics import term_forces
from airship_gym.model.kinematics import dcm_body_to_ned
from airship_gym.sim import _substeps

__all__ = ["advance", "advance_parallel", "measure"]

# columns of the flight array written by measure()
F_AIRSPEED, F_ALTITUDE, F_PHI, F_THETA, F_PSI = range(5)
# columns of the reward-term array
R_TRACK, R_EFFORT, R_RATE, R_LOAD = range(4)


@njit(cache=True, inline="always")
def _check_rows(a, mask, done):
    """0 if the masked rows may step, 1 if one of their actions is not finite, 2 if one of
    them has ended its episode (it must be reset first)."""
    for b in range(a.shape[0]):
        if mask[b]:
            if done[b]:
                return 2
            for j in range(a.shape[1]):
                if not np.isfinite(a[b, j]):
                    return 1
    return 0


@njit(cache=True, inline="always")
def _advance_row(b, X, U, GEN, WIND, PK, a, active, trim_a, act, limits, lag, lim, nT, dt, n,
                 ok, k):
    full = np.empty(4)
    for ch in range(4):
        full[ch] = trim_a[b, ch]
    for j in range(active.shape[0]):
        v = a[b, j]
        full[active[j]] = min(1.0, max(-1.0, v))
    for ch in range(4):
        tgt = 0.5 * (full[ch] + 1.0) * limits[ch] if ch == 2 else full[ch] * limits[ch]
        y = act[b, ch]
        d = tgt + (y - tgt) * lag[ch] - y
        d = min(lim[ch], max(-lim[ch], d))
        act[b, ch] = y + d
    U[b, 0] = act[b, 0]
    U[b, 1] = act[b, 1]
    for i in range(nT):
        U[b, 2 + i] = act[b, 2]
        U[b, 2 + nT + i] = act[b, 3]
    pk = PK[b] if PK.shape[0] > 1 else PK[0]
    xn = _substeps(X[b].copy(), U[b], GEN[b], WIND[b], pk, dt, n)
    good = True
    for v in xn:
        if not np.isfinite(v):
            good = False
            break
    if good:
        X[b] = xn
    ok[b] = good
    k[b] += 1


@njit(cache=True)
def advance(X, U, GEN, WIND, PK, mask, a, active, trim_a, act, limits, lag, lim, nT, dt, n,
            ok, k, done):
    """One control step of the masked rows, one after another. ``a`` (B, n_act) in action
    units (clipped here), ``active`` the channel of each action column, ``trim_a`` (B, 4) the
    trim in action units (held channels), ``act`` (B, 4) actuator positions (updated),
    ``lag`` = exp(-T / tau), ``lim`` = rate T. A row whose step diverged keeps its previous
    state and gets ok = False. PK: (1, L) shared constants or (B, L) per row. Returns the
    code of _check_rows; nothing changes unless it is 0."""
    code = _check_rows(a, mask, done)
    if code:
        return code
    for b in range(X.shape[0]):
        if mask[b]:
            _advance_row(b, X, U, GEN, WIND, PK, a, active, trim_a, act, limits, lag, lim, nT,
                         dt, n, ok, k)
    return 0


@njit(cache=True, parallel=True)
def advance_parallel(X, U, GEN, WIND, PK, mask, a, active, trim_a, act, limits, lag, lim, nT,
                     dt, n, ok, k, done):
    """:func:`advance` with the rows spread over numba's threads (rows are independent, so
    the result equals the serial one exactly)."""
    code = _check_rows(a, mask, done)
    if code:
        return code
    for b in prange(X.shape[0]):
        if mask[b]:
            _advance_row(b, X, U, GEN, WIND, PK, a, active, trim_a, act, limits, lag, lim, nT,
                         dt, n, ok, k)
    return 0


@njit(cache=True)
def measure(X, U, WIND, PK, variant, N, mask, accumulate, EI_psi2, M_w, et, cmd, scale,
            tracked, weights, a, a_prev, act, limits, sensor_idx, elastic_mode, q_ref, qd_ref,
            obs_scale, k, err_hist, peak, cost_sum, load_limit, obs, terms, ratio,
            station, moments, flight, cost, ok, envelope, max_steps, reward, status, done):
    """Loads, tracking errors, reward terms and observations of the masked rows.

    Loads: M_y = et q_v EI psi'', M_z = et q_l EI psi'' at the load stations (q the elastic
    state; q_s of Eq. 34 for the quasi-static variant; zero for rigid), ratio = max over the
    stations of hypot(M_y, M_z) / M_w. With ``accumulate`` (a step, not a reset) the reward
    terms (tracking, effort, rate, load and, on a failure ending, failure), the peak load, the
    cost and a_prev are updated, and ``status`` is set: 0 running,
    1 diverged (ok False), 2 wrinkling (ratio >= 1), 3 outside the envelope (|phi| >
    envelope[0], |theta| > envelope[1], airspeed outside envelope[2:4], |h - envelope[4]| >
    envelope[5]), 4 time limit (k >= max_steps, none of the others); ``done`` = status != 0.
    The step counter k never exceeds max_steps here (advance refuses a done row)."""
    n2 = 2 * N
    ns = M_w.shape[0]
    for b in range(X.shape[0]):
        if not mask[b]:
            continue
        x = X[b]
        pk = PK[b] if PK.shape[0] > 1 else PK[0]
        if variant == 0:
            q = x[13:13 + n2]              # a view: read only
        elif variant == 2:
            q = term_forces(x, U[b], WIND[b], pk)[1]
        else:
            q = np.zeros(n2)
        best = -1.0
        kbest = 0
        for s in range(ns):
            my = 0.0
            mz = 0.0
            for i in range(N):
                mz += q[i] * EI_psi2[i, s]
                my += q[N + i] * EI_psi2[i, s]
            my *= et[b]
            mz *= et[b]
            moments[b, 0, s] = my
            moments[b, 1, s] = mz
            r = np.sqrt(my * my + mz * mz) / M_w[s]
            if r > best:
                best = r
                kbest = s
        ratio[b] = best
        station[b] = kbest
        ### Flight quantities
        q0, q1, q2, q3 = x[3], x[4], x[5], x[6]
        phi = np.arctan2(2.0 * (q0 * q1 + q2 * q3), 1.0 - 2.0 * (q1 * q1 + q2 * q2))
        st = min(1.0, max(-1.0, 2.0 * (q0 * q2 - q3 * q1)))
        theta = np.arcsin(st)
        psi = np.arctan2(2.0 * (q0 * q3 + q1 * q2), 1.0 - 2.0 * (q2 * q2 + q3 * q3))
        R = dcm_body_to_ned(x[3:7])
        w0, w1, w2 = WIND[b, 0, 0], WIND[b, 0, 1], WIND[b, 0, 2]
        vv = 0.0
        for i in range(3):
            vi = x[7 + i] - (R[0, i] * w0 + R[1, i] * w1 + R[2, i] * w2)
            vv += vi * vi
        vair = np.sqrt(vv)
        h = -x[2]
        flight[b, F_AIRSPEED] = vair
        flight[b, F_ALTITUDE] = h
        flight[b, F_PHI] = phi
        flight[b, F_THETA] = theta
        flight[b, F_PSI] = psi
        e0 = vair - cmd[b, 0]
        e1 = h - cmd[b, 1]
        e2 = (psi - cmd[b, 2] + np.pi) % (2.0 * np.pi) - np.pi
        kk = min(k[b], err_hist.shape[1] - 1)      # defensive: never out of bounds
        err_hist[b, kk, 0] = e0
        err_hist[b, kk, 1] = e1
        err_hist[b, kk, 2] = e2
        ### Reward terms
        if accumulate:
            nt = 0.0
            st_ = 0.0
            es = (e0 / scale[0], e1 / scale[1], e2 / scale[2])
            for i in range(3):
                if tracked[i] != 0.0:
                    st_ += np.exp(-es[i] * es[i])
                    nt += 1.0
            terms[b, 0] = weights[0] * st_ / nt
            na = a.shape[1]
            ef = 0.0
            rt = 0.0
            for j in range(na):
                aj = min(1.0, max(-1.0, a[b, j]))
                ef += aj * aj
                d = aj - a_prev[b, j]
                rt += d * d
                a_prev[b, j] = aj
            terms[b, 1] = -weights[1] * ef / na
            terms[b, 2] = -weights[2] * rt / na
            terms[b, 3] = -weights[3] * best * best
            c_ = max(0.0, best - load_limit)
            cost[b] = c_
            cost_sum[b] += c_
            if best > peak[b]:
                peak[b] = best
            reward[b] = terms[b, 0] + terms[b, 1] + terms[b, 2] + terms[b, 3]
            if not ok[b]:
                status[b] = 1
            elif best >= 1.0:
                status[b] = 2
            elif (abs(phi) > envelope[0] or abs(theta) > envelope[1] or vair < envelope[2]
                  or vair > envelope[3] or abs(h - envelope[4]) > envelope[5]):
                status[b] = 3
            elif k[b] >= max_steps:
                status[b] = 4
            else:
                status[b] = 0
            # failure endings: the rest of the episode at the worst flying-step reward
            terms[b, 4] = 0.0
            if status[b] == 1 or status[b] == 2 or status[b] == 3:
                floor = weights[1] + 4.0 * weights[2] + weights[3]
                terms[b, 4] = -weights[4] * max(0, max_steps - k[b]) * floor
                reward[b] += terms[b, 4]
            done[b] = status[b] != 0
        ### Observation
        o = obs[b]
        o[0] = e0 / obs_scale[0]
        o[1] = e1 / obs_scale[1]
        o[2] = e2 / obs_scale[2]
        o[3] = x[7] / obs_scale[3]
        o[4] = x[8] / obs_scale[4]
        o[5] = x[9] / obs_scale[5]
        o[6] = x[10] / obs_scale[6]
        o[7] = x[11] / obs_scale[6]
        o[8] = x[12] / obs_scale[6]
        o[9] = phi / obs_scale[7]
        o[10] = theta / obs_scale[7]
        o[11] = act[b, 0] / limits[0]
        o[12] = act[b, 1] / limits[1]
        o[13] = 2.0 * act[b, 2] / limits[2] - 1.0
        o[14] = act[b, 3] / limits[3]
        if elastic_mode == 0:
            m = sensor_idx.shape[0]
            for j in range(m):
                s = sensor_idx[j]
                o[15 + j] = moments[b, 0, s] / M_w[s]
                o[15 + m + j] = moments[b, 1, s] / M_w[s]
        elif elastic_mode == 1:
            for i in range(n2):
                o[15 + i] = x[13 + i] / q_ref[i]
                o[15 + n2 + i] = x[13 + n2 + i] / qd_ref[i]
