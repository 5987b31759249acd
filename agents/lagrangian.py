"""PPO-Lagrangian on Stable-Baselines3: PPO on the reward less lambda x cost, with the
multiplier lambda learned from the episode cost against the budget.

The constrained problem is max_pi J_r(pi) subject to J_c(pi) <= d (J_c the expected episode
cost, d the budget). Its Lagrangian relaxation, min_{lambda >= 0} max_pi J_r - lambda (J_c - d),
is solved as in Ray, Achiam & Amodei (2019, "Benchmarking Safe Exploration in Deep RL", the
PPO-Lagrangian of Safety Gym) and OmniSafe's PPOLag, with one simplification stated here:

* the policy step is PPO on the penalised reward ``(r - lambda c) / (1 + lambda)`` (the
  scaling keeps the reward's size as lambda grows, as OmniSafe scales the advantages), with
  one critic for the penalised return instead of separate reward and cost critics;
* the multiplier step, after every rollout, is projected gradient ascent on the constraint
  violation of the episodes that ended in that rollout:
  ``lambda <- max(0, lambda + lr_lambda (J_c - d) / max(d, d_min))`` (the violation relative
  to the budget, so that ``lr_lambda`` does not depend on the cost's units).

:class:`CostPenalty` is the VecEnv wrapper that applies the penalty (it reads
``info["cost"]`` and ``info["episode_cost"]``); :class:`LagrangeUpdate` the callback that
updates lambda and logs it (``lagrangian/lambda``, ``lagrangian/episode_cost``).
:func:`save_state` / :func:`load_state` keep lambda beside each checkpoint (a JSON file, not
a pickle) so that ``scripts/train.py --resume`` continues with it.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnvWrapper

__all__ = ["CostPenalty", "LagrangeUpdate", "save_state", "load_state", "LAMBDA_FILE"]

LAMBDA_FILE = "lagrange.json"
D_MIN = 1e-3        # [bound] the divisor's floor for a zero budget (cost units per episode)


class CostPenalty(VecEnvWrapper):
    """Rewards become ``(r - lambda c) / (1 + lambda)``, ``c = info["cost"]``; keeps the
    episode costs of the episodes that end (``info["episode_cost"]``, the environments' sum)
    for the multiplier update."""

    def __init__(self, venv, budget: float, lam: float = 0.0):
        super().__init__(venv)
        if not np.isfinite(budget) or budget < 0:
            raise ValueError(f"cost budget must be finite and >= 0, got {budget!r}")
        self.budget = float(budget)
        self.lam = float(lam)
        self.ended_costs: list[float] = []

    def reset(self):
        return self.venv.reset()

    def step_wait(self):
        obs, rew, done, infos = self.venv.step_wait()
        cost = np.array([float(i.get("cost", 0.0)) for i in infos])
        for d, i in zip(done, infos, strict=True):
            if d and "episode_cost" in i:
                self.ended_costs.append(float(i["episode_cost"]))
        shaped = (rew - self.lam * cost) / (1.0 + self.lam)
        return obs, shaped.astype(np.float32), done, infos


class LagrangeUpdate(BaseCallback):
    """After each rollout: ``lambda <- max(0, lambda + lr (J_c - d) / max(d, D_MIN))``, J_c
    the mean cost of the episodes that ended in the rollout (no update if none did)."""

    def __init__(self, penalty: CostPenalty, lr: float = 0.05, verbose: int = 0):
        super().__init__(verbose)
        if not (np.isfinite(lr) and lr > 0):
            raise ValueError(f"lambda learning rate must be > 0, got {lr!r}")
        self.penalty = penalty
        self.lr = float(lr)
        self.history: list[tuple[int, float, float]] = []   # (timesteps, J_c, lambda)

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        p = self.penalty
        if not p.ended_costs:
            return
        jc = float(np.mean(p.ended_costs))
        p.ended_costs.clear()
        d = p.budget
        p.lam = max(0.0, p.lam + self.lr * (jc - d) / max(d, D_MIN))
        self.history.append((int(self.num_timesteps), jc, p.lam))
        self.logger.record("lagrangian/lambda", p.lam)
        self.logger.record("lagrangian/episode_cost", jc)


def save_state(path: str | Path, penalty: CostPenalty, timesteps: int) -> None:
    """Write lambda (and the budget) as JSON, atomically."""
    path = Path(path)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps({"lambda": penalty.lam, "budget": penalty.budget,
                               "timesteps": int(timesteps)}))
    tmp.replace(path)


def load_state(path: str | Path) -> float:
    """lambda from a file of :func:`save_state` (0.0 when there is none)."""
    path = Path(path)
    if not path.exists():
        return 0.0
    d = json.loads(path.read_text())
    lam = d.get("lambda")
    if not isinstance(lam, int | float) or not np.isfinite(lam) or lam < 0:
        raise ValueError(f"{path}: lambda must be a finite number >= 0, got {lam!r}")
    return float(lam)
