"""End-of-episode metrics of a tracking task, as pure functions of the error history (the
core keeps the history; ``AirshipCore.episode_metrics`` calls :func:`tracking_metrics` for
each tracked quantity).

Per tracked quantity with error history e_0..e_n (e_k = measured - commanded after k control
steps of T seconds; e_0 at the reset) and commanded change c = command - start:

* RMS error over steps 1..n;
* progress p_k = 1 + e_k / c (0 at the start, 1 on the command);
* rise time: from the first step with p >= 0.1 to the first with p >= 0.9 (10-90 %);
* settling time: the time after the last step outside the band max(5 % |c|, scale), 0 if the
  response never left it, undefined if the last step is outside;
* overshoot: max(0, max p - 1) in % of the change.

Rise, settling and overshoot need a commanded change above the tracking scale;
``METRIC_NOT_DEFINED`` (-1) marks them otherwise, and wherever the response never got there.
"""

from __future__ import annotations

import numpy as np

__all__ = ["METRIC_NOT_DEFINED", "tracking_metrics"]

METRIC_NOT_DEFINED = -1.0    # rise/settling time and overshoot without a commanded change


def tracking_metrics(e, change: float, scale: float, T: float) -> dict[str, float]:
    """``rms``, ``rise_time``, ``settling_time`` [s] and ``overshoot`` [%] of one tracked
    quantity from its error history ``e`` (n + 1 entries, module docstring)."""
    e = np.asarray(e, dtype=float)
    n = e.size - 1
    out = {"rms": float(np.sqrt(np.mean(e[1:] ** 2))) if n else 0.0,
           "rise_time": METRIC_NOT_DEFINED, "settling_time": METRIC_NOT_DEFINED,
           "overshoot": METRIC_NOT_DEFINED}
    if not (abs(change) > scale and n):
        return out
    t = np.arange(n + 1) * T
    prog = 1.0 + e / change
    i10 = np.flatnonzero(prog >= 0.1)
    i90 = np.flatnonzero(prog >= 0.9)
    if i10.size and i90.size:
        out["rise_time"] = float(t[i90[0]] - t[i10[0]])
    band = max(0.05 * abs(change), scale)
    outside = np.flatnonzero(np.abs(e) > band)
    if outside.size == 0 or outside[-1] < n:
        out["settling_time"] = float(t[outside[-1] + 1]) if outside.size else 0.0
    out["overshoot"] = float(max(0.0, np.max(prog) - 1.0) * 100.0)
    return out
