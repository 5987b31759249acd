"""The README and the hand-written pages under ``docs/``: every relative link resolves to a
file of the repository, the README stays a front page, the pages state the software as it is
(no issue numbers, no commit hashes), the constant layout table of ``docs/model.md`` is the
one ``airship_gym.model.layout`` declares, and the results table of ``docs/results.md`` is the
one the results command wrote (``docs/results/results.md``)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from airship_gym.benchmark.results import BEGIN, END
from airship_gym.model.layout import ARRAYS, SCALARS

ROOT = Path(__file__).resolve().parent.parent
PAGES = ("install", "tutorial", "model", "validation", "uncertainty", "benchmark", "results",
         "speed", "reliability", "developer")
FILES = [ROOT / "README.md"] + [ROOT / "docs" / f"{p}.md" for p in PAGES]
LAYOUT_BEGIN, LAYOUT_END = "<!-- layout:begin -->", "<!-- layout:end -->"

_FENCE = re.compile(r"^ {0,3}(`{3,}|~{3,})")
_CODE_SPAN = re.compile(r"(`+)(?!`).*?(?<!`)\1(?!`)")
_LINK = re.compile(r"!?\[(?:[^\[\]\n]|\[[^\[\]\n]*\])*\]"
                   r"\(\s*<?([^\s()<>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")


def _prose(text: str) -> str:
    """``text`` without fenced code blocks and code spans (links there are not links)."""
    out, fence = [], None
    for line in text.splitlines():
        m = _FENCE.match(line)
        if m:
            if fence is None:
                fence = m.group(1)[0] * len(m.group(1))
            elif m.group(1).startswith(fence):
                fence = None
            continue
        if fence is None:
            out.append(_CODE_SPAN.sub("", line))
    return "\n".join(out)


def _links(path: Path) -> list[str]:
    return [u for u in _LINK.findall(_prose(path.read_text()))
            if not _SCHEME.match(u) and not u.startswith(("#", "/"))]


def layout_table() -> str:
    """The Markdown table of every row of the constant buffer, in the buffer's order."""
    rows = ["| row | kind | shape | unit | what it is (equation) |", "|---|---|---|---|---|"]
    for s in SCALARS:
        kind = "count" if s.integer else "scalar"
        rows.append(f"| `{s.name}` | {kind} | | {s.unit} | {s.source} |")
    for a in ARRAYS:
        shape = " × ".join(str(e) for e in a.shape)
        rows.append(f"| `{a.name}` | array | {shape} | {a.unit} | {a.source} |")
    return "\n".join(rows)


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_every_relative_link_resolves(path):
    missing = []
    for url in _links(path):
        target = url.split("#", 1)[0].split("?", 1)[0]
        if target and not (path.parent / target).exists():
            missing.append(url)
    assert missing == [], f"{path.name}: links to nothing: {missing}"


def test_the_readme_is_a_front_page():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 260
    for command in ("make demo", "make test"):
        assert command in text
    assert "docs/" in text and "CITATION.cff" in text


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.name)
def test_no_issue_numbers_or_commit_hashes(path):
    text = path.read_text()
    assert re.findall(r"\b" + "iss" + r"ues?\s*#?\s*\d+", text, re.IGNORECASE) == []
    assert re.findall(r"\b(?:" + "com" + r"mits?|before|after)\s+`?[0-9a-f]{7,40}\b", text) == []
    assert "../shared" not in text


def test_model_page_layout_table_is_the_declared_one():
    text = (ROOT / "docs" / "model.md").read_text()
    between = text.split(LAYOUT_BEGIN, 1)[1].split(LAYOUT_END, 1)[0]
    assert between == "\n" + layout_table() + "\n"


def test_results_page_table_is_the_generated_one():
    text = (ROOT / "docs" / "results.md").read_text()
    between = text.split(BEGIN, 1)[1].split(END, 1)[0]
    assert between == "\n" + (ROOT / "docs" / "results" / "results.md").read_text()


def test_speed_page_learner_table_is_the_measured_one():
    """The SB3/sbx table of docs/speed.md rounds the numbers of the benchmark run it cites
    (docs/benchmark/learners.json, written from ``benchmark.py --sections learners``)."""
    import json

    run = json.loads((ROOT / "docs" / "benchmark" / "learners.json").read_text())
    text = (ROOT / "docs" / "speed.md").read_text()
    rows = {line.split(" | ")[0].lstrip("| ").split()[0]: line.rstrip(" |").split(" | ")[1:]
            for line in text.split("## The learners: SB3 and sbx", 1)[1].splitlines()
            if line.startswith(("| PPO", "| SAC", "| TQC"))}
    assert sorted(rows) == ["PPO", "SAC", "TQC"]
    for algo, cells in rows.items():
        a = algo.lower()
        assert cells == [f"{run[f'learners_{a}_sb3_steps_per_s']:.0f}",
                         f"{run[f'learners_{a}_sbx_steps_per_s']:.0f}",
                         f"{run[f'learners_{a}_sbx_over_sb3']:.2f}"], algo


def test_the_readme_results_are_the_published_ones():
    """The README's results table is the one ``results --front README.md`` writes from
    ``docs/results/results.json`` (every reference and learner per task, normalised, with
    wrinkled episodes and episode cost), and that file's rows are the archived runs'."""
    import json

    from airship_gym.benchmark.results import FRONT_BEGIN, FRONT_END, front_table

    text = (ROOT / "README.md").read_text()
    block = text.split(FRONT_BEGIN, 1)[1].split(FRONT_END, 1)[0]
    data = json.loads((ROOT / "docs" / "results" / "results.json").read_text())
    assert block == "\n" + front_table(data)
    for env_id in ("FlexAirshipGust-v3", "FlexAirshipGustSafe-v3"):
        assert [c["policy"] for c in data[env_id]["classical"]] == [
            "zero", "pid", "lqr", "lqr_flex", "mpc", "oracle"]
        for row in data[env_id]["learned"]:
            runs = sorted(p.name for p in (ROOT / "docs" / "results" / "runs" / env_id).glob(
                f"{row['algo']}_s*"))
            assert [e["run"] for e in row["per_seed"]] == runs


def test_the_readme_counts_the_finite_observation_bounds():
    import gymnasium as gym
    import numpy as np

    import airship_gym  # noqa: F401  (registers the ids)

    text = " ".join((ROOT / "README.md").read_text().split())
    for env_id in ("FlexAirship-v2", "FlexAirshipGust-v3", "FlexAirshipGustSafe-v3"):
        space = gym.make(env_id).observation_space
        finite = int(np.isfinite(space.high).sum())
        assert f"{space.shape[0]} observations ({finite} with finite bounds:" in text, env_id


def test_the_generated_eigen_files_and_the_validation_page_agree():
    """The ET sweep (``docs/eigen/et_sweep.json``), the eigen report and the validation page
    come from one model: at the file's ET the sweep's lowest instability is the report's
    flexible longitudinal oscillatory speed, and the page's ET table carries the sweep's
    speeds (a figure left from another airship file would disagree)."""
    import json
    import re

    sweep = json.loads((ROOT / "docs" / "eigen" / "et_sweep.json").read_text())
    lowest = {row["et_scale"]: min((i["speed_m_s"] for i in row["instabilities"]), default=None)
              for row in sweep["sweep"]}
    report = (ROOT / "docs" / "eigen" / "report.md").read_text()
    m = re.search(r"\| V\.B \| flexible: longitudinal oscillatory speed \[m/s\] \| 88 \| "
                  r"([0-9.]+) ", report)
    assert m and abs(lowest[1.0] - float(m.group(1))) < 0.05
    page = (ROOT / "docs" / "validation.md").read_text()
    for scale, speed in lowest.items():
        cell = "none to 130 m/s" if speed is None else f"{speed:.1f} m/s"
        assert re.search(rf"^\| {scale:g} \| [^|]+ \| {re.escape(cell)} \|", page, re.M), scale
