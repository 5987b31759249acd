"""The protocol's evaluation: a policy flown on the episodes of a seed split, one row of
metrics per episode.

    from airship_gym.benchmark import evaluate, table_score
    table = evaluate("lqr", "FlexAirshipGust-v2", split="test", episodes=20)
    table.summary()["mean_return"], table_score(table)

A policy is a reference controller by name (``zero``, ``pid``, ``lqr``, ``lqr_flex``), the
path of a saved Stable-Baselines3 model (:mod:`airship_gym.benchmark.policies`), or any object
with ``reset(env)`` and ``act(obs) -> action``. Actions are the policy's own, deterministic;
episode ``i`` of a split is the same flight for every policy (its seed fixes the start speed,
the commands and the wind).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from airship_gym.benchmark.splits import SUITE_VERSION, seeds
from airship_gym.numerics import mode as numerics_mode

__all__ = ["HISTORY", "EpisodeTable", "evaluate", "run_episode"]

HISTORY = ("t", "airspeed", "airspeed_cmd", "altitude", "altitude_cmd", "heading_error",
           "load_ratio", "reward")


def run_episode(env, policy, seed: int, history: dict | None = None) -> dict:
    """One deterministic episode from ``env.reset(seed=seed)``; its metrics. With ``history``
    (a dict), the time histories of HISTORY and the actions (``action_<channel>``) are
    filled in as arrays. RuntimeError if the policy returns a non-finite action."""
    from airship_gym.envs.tables import OBS_INDEX, OBS_SCALES

    obs, _ = env.reset(seed=seed)
    policy.reset(env)
    ret, effort, n = 0.0, 0.0, 0
    core = env.unwrapped.core
    hist = {k: [] for k in HISTORY} if history is not None else None
    acts = []
    while True:
        a = np.asarray(policy.act(obs))
        if not np.all(np.isfinite(a)):
            raise RuntimeError(f"policy {getattr(policy, 'name', policy)!r} returned a "
                               f"non-finite action {a} at step {n} of seed {seed}")
        obs, r, term, trunc, info = env.step(a)
        ret += r
        effort += float(np.mean(np.square(np.clip(a, -1.0, 1.0))))
        n += 1
        if hist is not None:
            hist["t"].append(n * core.T)
            for k in HISTORY[1:6]:
                if k == "heading_error":
                    e = obs[OBS_INDEX["heading_error"]] * OBS_SCALES["heading_error"]
                    hist[k].append(float(np.degrees(e)))
                else:
                    hist[k].append(info[k])
            hist["load_ratio"].append(info["load_ratio"])
            hist["reward"].append(r)
            acts.append(np.clip(a, -1.0, 1.0))
        if term or trunc:
            break
    if hist is not None:
        history.update({k: np.asarray(v) for k, v in hist.items()})
        A = np.asarray(acts).reshape(len(acts), -1)
        for j, ch in enumerate(core.act_names):
            history[f"action_{ch}"] = A[:, j]
    out = {"seed": seed, "return": ret, "steps": n, "control_effort": effort / n,
           "termination": info.get("termination", "time_limit"),
           "structural_failure": info.get("termination") == "wrinkling"}
    out.update({k: v for k, v in info.items() if k.startswith(("rms_", "peak_", "episode_"))})
    return out


@dataclass
class EpisodeTable:
    """The episodes of one policy on one id and split: ``rows`` (one dict of metrics per
    episode, in split order), with the policy's name, the id, the split and the cost budget
    of a constrained id. ``history`` holds one episode's time histories when asked for."""

    policy: str
    env_id: str
    split: str
    rows: list[dict]
    cost_budget: float | None = None
    history: dict = field(default_factory=dict)

    @property
    def episodes(self) -> int:
        return len(self.rows)

    def returns(self) -> np.ndarray:
        """(episodes,) episode returns."""
        return np.array([r["return"] for r in self.rows])

    def summary(self) -> dict:
        """Means over the episodes: ``mean_return``, ``std_return``, ``mean_peak_load_ratio``,
        ``structural_failures`` (a count), ``mean_control_effort``, ``mean_steps``,
        ``mean_episode_cost`` (``cost_budget`` on a constrained id) and ``mean_rms_<q>`` of
        each tracked quantity; with the policy, id, split, suite version and ``numerics``
        (:func:`airship_gym.numerics.mode`: the bits are those of the tables when portable)."""
        rows, R = self.rows, self.returns()
        out = {"policy": self.policy, "env": self.env_id, "split": self.split,
               "suite_version": SUITE_VERSION, "episodes": self.episodes,
               "mean_return": float(R.mean()), "std_return": float(R.std()),
               "mean_peak_load_ratio": float(np.mean([r["peak_load_ratio"] for r in rows])),
               "structural_failures": int(sum(r["structural_failure"] for r in rows)),
               "mean_control_effort": float(np.mean([r["control_effort"] for r in rows])),
               "mean_steps": float(np.mean([r["steps"] for r in rows])),
               "mean_episode_cost": float(np.mean([r["episode_cost"] for r in rows])),
               "numerics": numerics_mode()}
        if self.cost_budget is not None:
            out["cost_budget"] = float(self.cost_budget)
        for k in rows[0]:
            if k.startswith("rms_"):
                out[f"mean_{k}"] = float(np.mean([r[k] for r in rows]))
        return out


def evaluate(policy, env_id: str, split: str = "test", episodes: int = 20,
             history_episode: int | None = None, trust_files: bool = False,
             env_kwargs: dict | None = None) -> EpisodeTable:
    """Fly ``policy`` (module docstring) on the first ``episodes`` episodes of ``split``
    (``validation`` or ``test``) of ``env_id``: an :class:`EpisodeTable`. With
    ``history_episode``, that episode's time histories go to ``table.history``;
    ``trust_files`` loads a model file without its run folder's seal; ``env_kwargs`` go to
    ``gymnasium.make`` (a variant of the id: not what the published scores fly)."""
    import gymnasium as gym

    import airship_gym  # noqa: F401  (registers the ids)
    from airship_gym.benchmark.policies import load_policy

    ep_seeds = seeds(split, episodes)
    if history_episode is not None and not 0 <= history_episode < episodes:
        raise ValueError(f"plot_episode must be in 0..{episodes - 1}, got {history_episode}")
    if isinstance(policy, str):
        policy = load_policy(policy, trust_files)
    env = gym.make(env_id, **(env_kwargs or {}))
    try:
        rows, hist = [], {}
        for i, s in enumerate(ep_seeds):
            rows.append(run_episode(env, policy, s, hist if i == history_episode else None))
        budget = env.unwrapped.cost_budget
    finally:
        env.close()
    return EpisodeTable(getattr(policy, "name", type(policy).__name__), env_id, split, rows,
                        None if budget is None else float(budget), hist)
