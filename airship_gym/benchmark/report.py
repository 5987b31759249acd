"""Reports of an evaluation: a Markdown comparison table, per-episode CSV and summaries,
and the time histories of one episode of several policies in one figure.

:func:`compare` flies several policies on the same episodes of a split
(:func:`airship_gym.benchmark.episodes.evaluate`) and writes, with ``out``, per policy
``<name>/episodes.csv`` and ``<name>/summary.json`` (directly in ``out`` for one policy),
``comparison.md`` and ``history.png``. Every policy is loaded (a model file that would need
an unsealed pickle refused) and the output folder checked writable before the first
episode runs.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

from airship_gym.benchmark.episodes import evaluate
from airship_gym.benchmark.policies import load_policy
from airship_gym.benchmark.runs import check_writable
from airship_gym.benchmark.scores import table_score

__all__ = ["TABLE_COLUMNS", "compare", "comparison_table", "plot_histories"]


TABLE_COLUMNS = (("mean_return", "return", "{:.1f}"), ("mean_rms_airspeed_error",
                 "RMS e_V [m/s]", "{:.2f}"), ("mean_rms_altitude_error", "RMS e_h [m]",
                 "{:.2f}"), ("mean_rms_heading_error", "RMS e_psi [deg]", "{:.2f}"),
                 ("mean_peak_load_ratio", "peak M/M_w", "{:.3f}"),
                 ("structural_failures", "wrinkled", "{:d}"),
                 ("mean_control_effort", "effort", "{:.3f}"))


def comparison_table(summaries: list[dict]) -> str:
    """A Markdown table, one row per policy (return as mean +- std over the episodes; the
    heading error in degrees, the unit of the episode metrics in ``info``)."""
    cols = [c for c in TABLE_COLUMNS if all(c[0] in s for s in summaries)]
    lines = ["| policy | " + " | ".join(h for _, h, _ in cols) + " |",
             "|---" * (len(cols) + 1) + "|"]
    for s in summaries:
        cells = []
        for k, _, fmt in cols:
            v = s[k]
            if k == "mean_return":
                cells.append(f"{v:.1f} ± {s['std_return']:.1f}")
            else:             # the heading error comes in degrees, as info gives it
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
    fig.suptitle(f"{summaries[0]['env']}: {summaries[0].get('split', 'test')} episode "
                 f"{summaries[0].get('history_episode', 0)}",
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
    (out / "summary.json").write_text(json.dumps(summary, indent=1))


def compare(specs: list[str], env_id: str, episodes: int, out: str | Path | None = None,
            plot_episode: int = 0, trust_files: bool = False,
            split: str = "test") -> list[dict]:
    """Evaluate several policies on the same episodes of ``split``: their summaries (with
    ``normalised_score``); with ``out``, write them (module docstring)."""
    # every policy is loaded (a model file refused) before the first episode
    policies = [load_policy(spec, trust_files) for spec in specs]
    if out:
        out = check_writable(out)
    results, hists = [], []
    for policy in policies:
        t = evaluate(policy, env_id, split, episodes, plot_episode if out else None)
        s = t.summary()
        s["normalised_score"] = table_score(t)
        results.append(s)
        hists.append(dict(s, history=t.history, history_episode=plot_episode))
        if out:
            _write_rows(out / s["policy"] if len(specs) > 1 else out, s, t.rows)
    if out:
        (out / "comparison.md").write_text(comparison_table(results) + "\n")
        plot_histories(hists, out / "history.png")
    return results
