"""Frequency response of the linearised model (the paper's Sec. IV.D, Fig. 13).

G(j w) = C (j w I - A)^-1 B + D evaluated directly (a linear solve per frequency; the models
have at most 16 states), for the pairs the paper plots: pitch rate q to elevator delta_E and
yaw rate r to rudder delta_R.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from airship_gym.analysis.linearize import LinearModel

__all__ = ["FrequencyResponse", "frequency_response", "bode_pairs", "plot_bode",
           "PAPER_PAIRS"]

PAPER_PAIRS = (("q", "delta_E"), ("r", "delta_R"))


@dataclass(frozen=True)
class FrequencyResponse:
    omega: np.ndarray          # rad/s
    response: np.ndarray       # complex, (n_omega,)
    output: str
    input: str
    variant: str
    airspeed: float

    @property
    def magnitude_db(self):
        return 20.0 * np.log10(np.maximum(np.abs(self.response), 1e-300))

    @property
    def phase_deg(self):
        return np.rad2deg(np.unwrap(np.angle(self.response)))

    def peak(self):
        """(omega, magnitude in dB) of the largest magnitude."""
        k = int(np.argmax(np.abs(self.response)))
        return float(self.omega[k]), float(self.magnitude_db[k])


def frequency_response(lin: LinearModel, output: str, inp: str, omega) -> FrequencyResponse:
    """G(j omega) from input ``inp`` to output ``output`` (names of the linear model)."""
    if output not in lin.outputs:
        raise ValueError(f"output {output!r} not in {lin.outputs}")
    if inp not in lin.inputs:
        raise ValueError(f"input {inp!r} not in {lin.inputs}")
    omega = np.asarray(omega, dtype=float)
    i, j = lin.outputs.index(output), lin.inputs.index(inp)
    n = lin.A.shape[0]
    b = lin.B[:, j].astype(complex)
    resp = np.empty(omega.size, dtype=complex)
    for k, w in enumerate(omega):
        x = np.linalg.solve(1j * w * np.eye(n) - lin.A, b)
        resp[k] = lin.C[i] @ x + lin.D[i, j]
    return FrequencyResponse(omega, resp, output, inp, lin.variant, lin.airspeed)


def bode_pairs(models: list[LinearModel], omega=None) -> list[FrequencyResponse]:
    """q/delta_E and r/delta_R for each model (the paper's Fig. 13)."""
    omega = np.logspace(-2, 2, 400) if omega is None else omega
    return [frequency_response(m, o, i, omega) for m in models for o, i in PAPER_PAIRS]


def plot_bode(responses: list[FrequencyResponse], path) -> Path:
    """Magnitude and phase against frequency, one column per input/output pair."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pairs = []
    for r in responses:
        if (r.output, r.input) not in pairs:
            pairs.append((r.output, r.input))
    fig, axes = plt.subplots(2, len(pairs), figsize=(4.2 * len(pairs), 5.2), squeeze=False,
                             sharex=True)
    for col, (o, i) in enumerate(pairs):
        for r in responses:
            if (r.output, r.input) != (o, i):
                continue
            style = "-" if r.variant == "flexible" else "--"
            axes[0, col].semilogx(r.omega, r.magnitude_db, style, label=r.variant)
            axes[1, col].semilogx(r.omega, r.phase_deg, style, label=r.variant)
        axes[0, col].set_title(f"{o} / {i} at {responses[0].airspeed:g} m/s", fontsize=9)
        axes[0, col].set_ylabel("magnitude [dB]")
        axes[1, col].set_ylabel("phase [deg]")
        axes[1, col].set_xlabel("frequency [rad/s]")
        for ax in axes[:, col]:
            ax.grid(True, which="both", alpha=0.3)
        axes[0, col].legend(fontsize=8)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path
