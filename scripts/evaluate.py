"""Evaluate policies on the fixed evaluation suite of a task: per-episode metrics, a summary,
a comparison table and time-history plots.

    python scripts/evaluate.py --policy pid --env FlexAirshipPitch-v0 --episodes 5 --json
    python scripts/evaluate.py --policy zero,pid,lqr,lqr_flex --env FlexAirship-v0 --out out/cmp

``--policy``: one or several (comma-separated) of ``zero``, ``pid``, ``lqr``, ``lqr_flex``
(``agents/``), or the path of a saved Stable-Baselines3 model (``.zip``; PPO, SAC, TD3,
TQC or CrossQ (PPO-Lagrangian saves a PPO model),
actions deterministic; the ``vecnormalize.pkl`` beside it, if any, normalises the
observations). Episodes use the suite's seeds ``SUITE_SEEDS`` (version ``SUITE_VERSION``):
episode i of every policy meets the same start, commands and wind. ``--json`` prints one
object with ``mean_return``, ``std_return``, ``normalised_score`` (zero-action = 0, LQR = 1 on
the same episodes), ``mean_episode_cost`` (and ``cost_budget`` on a constrained id),
``mean_peak_load_ratio``, ``structural_failures`` and the other means (several policies:
``{"env", "suite_version", "results": [one such object per policy]}``); otherwise a Markdown
table with one row per policy. ``--out DIR`` writes, per policy, ``<name>/episodes.csv`` and
``<name>/summary.json`` (directly in DIR for one policy), ``comparison.md`` and
``history.png``: the time histories of suite episode ``--plot_episode`` (commands and
responses, actions, bending load) of every policy in one figure.

Model zips and ``vecnormalize.pkl`` are pickles, which run code when loaded: a model is loaded
only from a run folder of ``scripts/train.py`` (its folder, or the one above for
``eval/best_model.zip`` and ``checkpoints/``, holds the ``meta.json`` train.py writes;
``scripts/_safety.py``), unless ``--trust_files``; otherwise the script prints why in one line
and exits with status 2, before any policy runs.
"""

from __future__ import annotations

import csv
import functools
import json
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _cli import parse_args  # noqa: E402
from _safety import InputError, check_trusted, run_folder  # noqa: E402

import airship_gym  # noqa: E402,F401  (registers the ids)
from agents.controllers import make_policy  # noqa: E402
from airship_gym.envs.tables import OBS_INDEX, OBS_SCALES  # noqa: E402

SUITE_VERSION = 1
NORMALISERS = ("zero", "lqr")      # the policies scored 0 and 1 by normalised_score
SUITE_SEEDS = tuple(10_000 + i for i in range(100))     # episode i uses SUITE_SEEDS[i]


@dataclass
class Args:
    """Command-line arguments (one per field)."""

    policy: str = "pid"
    """zero, pid, lqr, lqr_flex or the path of a saved SB3 model (.zip); several: comma-separated"""
    env: str = "FlexAirshipPitch-v0"
    """registered environment id"""
    episodes: int = 5
    """episodes of the suite to run (at most len(SUITE_SEEDS))"""
    json: bool = False
    """print one JSON object instead of a table"""
    out: str = ""
    """directory for the per-episode CSV, summaries, table and plot (nothing written if empty)"""
    plot_episode: int = 0
    """suite episode whose time histories are plotted (with --out)"""
    trust_files: bool = False
    """load model zips (and vecnormalize.pkl) from outside train.py's run folders (pickles run
    code when loaded)"""


class _SB3Policy:
    def __init__(self, path: str, trust_files: bool = False):
        import stable_baselines3 as sb3

        check_trusted(path, trust_files)     # the zip and vecnormalize.pkl are pickles
        last = None
        classes = [sb3.PPO, sb3.SAC, sb3.TD3]
        try:
            import sb3_contrib

            classes += [sb3_contrib.TQC, sb3_contrib.CrossQ]
        except ImportError:          # the [train] extra without sb3-contrib
            pass
        for cls in classes:
            try:
                self.model = cls.load(path, device="cpu")
                break
            except Exception as exc:      # not this algorithm's file: try the next
                last = exc
        else:
            raise ValueError(f"{path}: not a PPO, SAC, TD3, TQC or CrossQ model ({last})")
        p = Path(path)
        # run folders hold model.zip (final) and eval/best_model.zip: name them by the run
        self.name = p.stem if p.stem not in ("model", "best_model") else (
            p.parent.name if p.stem == "model" else f"{p.parent.parent.name}_best")
        # VecNormalize statistics saved beside the model by scripts/train.py
        self.norm = None
        stats = norm_stats_file(path)
        if stats.exists():
            import pickle

            with open(stats, "rb") as fh:
                self.norm = pickle.load(fh)
        elif (how := run_normalises(path)) is not None:
            raise InputError(
                f"{path}: its run normalises the observations (config.json: normalize {how}), "
                f"but this model's VecNormalize statistics ({stats.name} beside it) are "
                "missing, and without them the policy would be scored on raw observations. "
                "Runs trained before eval/vecnormalize.pkl was written have them only for "
                "model.zip and checkpoints/model_<N>_steps.zip: evaluate one of those")

    def reset(self, env):
        pass

    def act(self, obs):
        if self.norm is not None:
            obs = self.norm.normalize_obs(obs)
        return self.model.predict(obs, deterministic=True)[0]


def norm_stats_file(path: str | Path) -> Path:
    """The VecNormalize statistics that belong to a model file of scripts/train.py:
    ``checkpoints/model_<N>_steps.zip`` has ``model_vecnormalize_<N>_steps.pkl`` (SB3's
    CheckpointCallback), ``model.zip`` and ``eval/best_model.zip`` a ``vecnormalize.pkl``
    beside them (the final statistics, and those of the best evaluation)."""
    p = Path(path)
    m = re.fullmatch(r"(.+)_(\d+)_steps\.zip", p.name)
    return p.with_name(f"{m[1]}_vecnormalize_{m[2]}_steps.pkl" if m else "vecnormalize.pkl")


def run_normalises(path: str | Path) -> str | None:
    """The ``normalize`` setting of the model's run (its ``config.json``, as text) when the
    run normalised the observations, else None (no run folder, or no normalisation)."""
    run = run_folder(path)
    cfg = run / "config.json" if run is not None else None
    if cfg is None or not cfg.is_file():
        return None
    try:
        norm = json.loads(cfg.read_text()).get("hyperparameters", {}).get("normalize", False)
    except (OSError, UnicodeDecodeError, ValueError, AttributeError) as exc:
        raise InputError(f"{cfg} is not readable JSON ({exc})") from None
    from train import normalize_kwargs  # the parse train.py trained with

    kw = normalize_kwargs(norm)
    return repr(norm) if kw is not None and kw.get("norm_obs", True) else None


def _is_model(spec: str) -> bool:
    return spec.endswith(".zip") or Path(spec).exists()


def load_policy(spec: str, trust_files: bool = False):
    """A controller of agents/ by name, or a saved SB3 model by path (``trust_files``: also
    from outside train.py's run folders)."""
    if _is_model(spec):
        return _SB3Policy(spec, trust_files)
    return make_policy(spec)


HISTORY = ("t", "airspeed", "airspeed_cmd", "altitude", "altitude_cmd", "heading_error",
           "load_ratio", "reward")


def run_episode(env, policy, seed: int, history: dict | None = None) -> dict:
    """One deterministic episode; its metrics. With ``history`` (a dict), the time histories
    of HISTORY and the actions (``action_<channel>``) are filled in as arrays."""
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


def evaluate(policy_spec: str, env_id: str, episodes: int, history_episode: int | None = None,
             trust_files: bool = False) -> tuple[dict, list[dict]]:
    """Run one policy on the first ``episodes`` suite seeds: (summary, per-episode rows).
    With ``history_episode``, the summary's ``"history"`` holds that episode's histories;
    ``trust_files``: load a model also from outside train.py's run folders."""
    if not 1 <= episodes <= len(SUITE_SEEDS):
        raise ValueError(f"episodes must be in 1..{len(SUITE_SEEDS)}, got {episodes}")
    if history_episode is not None and not 0 <= history_episode < episodes:
        raise ValueError(f"plot_episode must be in 0..{episodes - 1}, got {history_episode}")
    policy = load_policy(policy_spec, trust_files)
    env = gym.make(env_id)
    rows, hist = [], {}
    for i, s in enumerate(SUITE_SEEDS[:episodes]):
        rows.append(run_episode(env, policy, s, hist if i == history_episode else None))
    R = np.array([r["return"] for r in rows])
    summary = {"policy": getattr(policy, "name", policy_spec), "env": env_id,
               "suite_version": SUITE_VERSION, "episodes": episodes,
               "mean_return": float(R.mean()), "std_return": float(R.std()),
               "mean_peak_load_ratio": float(np.mean([r["peak_load_ratio"] for r in rows])),
               "structural_failures": int(sum(r["structural_failure"] for r in rows)),
               "mean_control_effort": float(np.mean([r["control_effort"] for r in rows])),
               "mean_steps": float(np.mean([r["steps"] for r in rows])),
               "mean_episode_cost": float(np.mean([r["episode_cost"] for r in rows]))}
    budget = env.unwrapped.cost_budget
    if budget is not None:
        summary["cost_budget"] = float(budget)
    for k in rows[0]:
        if k.startswith("rms_"):
            summary[f"mean_{k}"] = float(np.mean([r[k] for r in rows]))
    if history_episode is not None:
        summary["history"] = hist
    summary["normalised_score"] = normalised_score(summary["mean_return"], env_id, episodes,
                                                   summary["policy"])
    return summary, rows


@functools.lru_cache(maxsize=32)
def reference_returns(env_id: str, episodes: int) -> tuple[float, float]:
    """(zero-action, LQR) mean returns on the first ``episodes`` suite episodes: the 0 and 1
    of the normalised score (computed once per process)."""
    out = []
    for name in NORMALISERS:
        policy = make_policy(name)
        env = gym.make(env_id)
        out.append(float(np.mean([run_episode(env, policy, s)["return"]
                                  for s in SUITE_SEEDS[:episodes]])))
        env.close()
    return out[0], out[1]


def normalised_score(mean_return: float, env_id: str, episodes: int, policy: str = "") -> float:
    """(R - R_zero) / (R_lqr - R_zero) on the same suite episodes: zero-action = 0, LQR = 1
    (exactly, for those two policies)."""
    if policy in NORMALISERS:
        return float(NORMALISERS.index(policy))
    r0, r1 = reference_returns(env_id, episodes)
    return float((mean_return - r0) / (r1 - r0))


TABLE_COLUMNS = (("mean_return", "return", "{:.1f}"), ("mean_rms_airspeed_error",
                 "RMS e_V [m/s]", "{:.2f}"), ("mean_rms_altitude_error", "RMS e_h [m]",
                 "{:.2f}"), ("mean_rms_heading_error", "RMS e_psi [deg]", "{:.2f}"),
                 ("mean_peak_load_ratio", "peak M/M_w", "{:.3f}"),
                 ("structural_failures", "wrinkled", "{:d}"),
                 ("mean_control_effort", "effort", "{:.3f}"))


def comparison_table(summaries: list[dict]) -> str:
    """A Markdown table, one row per policy (return as mean +- std over the episodes; the
    heading error in degrees)."""
    cols = [c for c in TABLE_COLUMNS if all(c[0] in s for s in summaries)]
    lines = ["| policy | " + " | ".join(h for _, h, _ in cols) + " |",
             "|---" * (len(cols) + 1) + "|"]
    for s in summaries:
        cells = []
        for k, _, fmt in cols:
            v = s[k]
            if k == "mean_return":
                cells.append(f"{v:.1f} ± {s['std_return']:.1f}")
            elif k == "mean_rms_heading_error":
                cells.append(fmt.format(np.degrees(v)))
            else:
                cells.append(fmt.format(v))
        lines.append(f"| {s['policy']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def plot_histories(summaries: list[dict], path: str | Path) -> Path:
    """One figure: tracked quantities against their commands, actions, bending load."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    hs = [(s["policy"], s["history"]) for s in summaries]
    chans = [k for k in hs[0][1] if k.startswith("action_")]
    panels = [("airspeed", "airspeed [m/s]"), ("altitude", "altitude [m]"),
              ("heading_error", "heading error [deg]")] + [(k, k.replace("_", " ") + " [-]")
                                                           for k in chans] + \
             [("load_ratio", "M_b / M_w [-]")]
    fig, axes = plt.subplots(len(panels), 1, figsize=(6.0, 1.35 * len(panels) + 0.6),
                             sharex=True)
    for ax, (k, label) in zip(axes, panels, strict=True):
        for j, (name, h) in enumerate(hs):
            ax.plot(h["t"], h[k], lw=1.0, color=f"C{j}", label=name)
        if f"{k}_cmd" in hs[0][1]:
            ax.plot(hs[0][1]["t"], hs[0][1][f"{k}_cmd"], "k--", lw=0.8, label="command")
        if k == "load_ratio":
            ax.axhline(1.0, color="r", lw=0.8, ls=":", label="wrinkling")
        ax.set_ylabel(label, fontsize=7)
        ax.tick_params(labelsize=7)
    axes[0].legend(fontsize=6, ncol=min(len(hs) + 1, 4), loc="best")
    axes[-1].set_xlabel("t [s]", fontsize=8)
    fig.suptitle(f"{summaries[0]['env']}: suite episode {summaries[0].get('history_episode', 0)}",
                 fontsize=8)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _write_rows(out: Path, summary: dict, rows: list[dict]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    keys = sorted({k for r in rows for k in r})
    with open(out / "episodes.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    (out / "summary.json").write_text(json.dumps(
        {k: v for k, v in summary.items() if k != "history"}, indent=1))


def compare(specs: list[str], env_id: str, episodes: int, out: str | Path | None = None,
            plot_episode: int = 0, trust_files: bool = False) -> list[dict]:
    """Evaluate several policies on the same suite episodes; with ``out``, write their rows,
    summaries, ``comparison.md`` and ``history.png``. Every model is checked (``trust_files``)
    before the first policy runs."""
    for spec in specs:
        if _is_model(spec):
            check_trusted(spec, trust_files)
    results = []
    for spec in specs:
        s, rows = evaluate(spec, env_id, episodes, plot_episode if out else None, trust_files)
        s["history_episode"] = plot_episode
        results.append(s)
        if out:
            _write_rows(Path(out) / s["policy"] if len(specs) > 1 else Path(out), s, rows)
    if out:
        out = Path(out)
        (out / "comparison.md").write_text(comparison_table(results) + "\n")
        plot_histories(results, out / "history.png")
    for s in results:
        s.pop("history", None)
        s.pop("history_episode", None)
    return results


def main(argv=None) -> int:
    args = parse_args(Args, argv, __doc__.splitlines()[0])
    specs = [p.strip() for p in args.policy.split(",") if p.strip()]
    if not specs:
        raise SystemExit("--policy names no policy")
    try:
        results = compare(specs, args.env, args.episodes, args.out or None, args.plot_episode,
                          args.trust_files)
    except InputError as exc:
        print(f"evaluate.py: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(results[0] if len(results) == 1 else
                         {"env": args.env, "suite_version": SUITE_VERSION,
                          "results": results}))
    else:
        print(comparison_table(results))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
