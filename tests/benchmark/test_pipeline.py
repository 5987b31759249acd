"""The baseline pipeline end to end: the demo (train PPO, compare with the classical
controllers, table and plots), the results command on run folders, several policies in one
evaluation, and the Ray Tune sweep."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from _inprocess import run_script

ROOT = Path(__file__).resolve().parents[2]
PY = sys.executable


def _run(script, *args):
    """A subprocess, for the Ray sweep only (Ray starts its own workers); the other scripts
    run in process (``_inprocess.run_script``)."""
    r = subprocess.run([PY, str(ROOT / "scripts" / script), *map(str, args)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-3000:]
    return r.stdout


def _in(script, *args):
    return run_script(script, *args)[0]


def _results(*args):
    """The results command on runs trained here (from this working tree, clean or not; fewer
    seeds and episodes than a published row)."""
    return _in("results", "--allow_dirty", "--draft", *args)


@pytest.fixture(scope="module")
def demo_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    stdout = _in("demo", "--timesteps", 1024, "--episodes", 1, "--out", out, "--no-progress")
    return out, stdout


def test_demo_trains_evaluates_and_writes_the_comparison(demo_dir):
    out, stdout = demo_dir
    table = (out / "comparison.md").read_text()
    rows = [line for line in table.splitlines() if line.startswith("| ")][1:]
    assert [r.split("|")[1].strip() for r in rows] == ["ppo", "zero", "pid", "lqr",
                                                      "lqr_flex"]
    assert table in stdout
    for f in ("history.png", "learning_curve.png", "ppo/model.zip", "ppo/vecnormalize.pkl",
              "ppo/meta.json", "pid/episodes.csv", "ppo/summary.json"):
        assert (out / f).exists(), f
    meta = json.loads((out / "ppo" / "meta.json").read_text())
    assert meta["train_seconds"] > 0
    # the request is rounded up to whole PPO rollouts (4,096 steps), and the run (and its
    # progress bar) ends at the count the demo prints
    assert "for 4,096 steps (1 rollouts of 4,096)" in stdout and meta["timesteps"] == 4096
    # the normalised scores, zero-action 0 and LQR 1 exactly
    assert "normalised score (zero-action 0, LQR 1" in stdout
    assert "  zero               0.00" in stdout and "  lqr                1.00" in stdout
    assert "PPO (this run)" in stdout
    # the paths it names are the ones it wrote (here outside the working directory: absolute)
    assert f"wrote {out.resolve()}/comparison.md" in stdout
    assert f"the run folder {(out / 'ppo').resolve()}" in stdout
    assert json.loads((out / "ppo" / "summary.json").read_text())["env"] == "FlexAirshipPitch-v2"


def test_results_table_from_run_folders(demo_dir, tmp_path):
    out, _ = demo_dir
    runs = tmp_path / "runs" / "FlexAirshipPitch-v2"
    for seed in (0, 1):      # the same trained run twice stands for two seeds
        shutil.copytree(out / "ppo", runs / f"ppo_s{seed}")
    readme = tmp_path / "README.md"
    readme.write_text("intro\n<!-- results:begin -->\nold\n<!-- results:end -->\nrest\n")
    front = tmp_path / "FRONT.md"
    front.write_text("top\n<!-- front:begin -->\nold\n<!-- front:end -->\nend\n")
    _results("--runs", tmp_path / "runs", "--episodes", 1, "--out",
         tmp_path / "res", "--controllers", "zero", "--readme", readme, "--front", front)
    md = (tmp_path / "res" / "results.md").read_text()
    from airship_gym.benchmark.results import front_table

    table = front_table(json.loads((tmp_path / "res" / "results.json").read_text()))
    assert front.read_text() == f"top\n<!-- front:begin -->\n{table}<!-- front:end -->\nend\n"
    assert "| `FlexAirshipPitch-v2` | PPO (2 seeds x " in table
    assert "| zero-action | 0.00 |" in table
    assert "PPO (2 seeds)" in md and "| zero | 0.00 |" in md and "| lqr | 1.00 |" in md
    assert "training steps per seed" in md and "IQM [95 % CI]" in md
    # identical seeds: the over-seed std is 0, the IQM's CI a point
    data = json.loads((tmp_path / "res" / "results.json").read_text())
    row = data["FlexAirshipPitch-v2"]["learned"][0]
    assert row["seeds"] == 2 and row["std_return"] == 0.0
    st = data["FlexAirshipPitch-v2"]["rliable"]["ppo"]
    score = row["per_seed"][0]["normalised_score"]
    assert st["iqm"] == pytest.approx(score) and st["ci_low"] == st["ci_high"] == st["iqm"]
    assert st["n_seeds"] == 2 and 0.0 <= st["p_improve_over_pid"] <= 1.0
    for fig in ("learning_curves.png", "performance_profiles.png"):
        assert (tmp_path / "res" / fig).exists()
    # the archive holds the raw numbers, the final weights and their JSON statistics (no
    # pickle), reproduces the table and re-scores the row
    _results("--runs", tmp_path / "runs", "--episodes", 1, "--out", tmp_path / "res2",
        "--controllers", "zero", "--archive", tmp_path / "archive")
    arch = tmp_path / "archive" / "FlexAirshipPitch-v2" / "ppo_s0"
    assert sorted(p.name for p in arch.iterdir()) == [
        "config.json", "evaluations.json", "meta.json", "model.zip", "suite_eval_v1_1.json",
        "vecnormalize.json"]
    from airship_gym.benchmark import evaluate

    again = evaluate(str(arch / "model.zip"), "FlexAirshipPitch-v2", "test", 1).summary()
    cached = json.loads((arch / "suite_eval_v1_1.json").read_text())
    assert again["mean_return"] == cached["mean_return"]
    _results("--runs", tmp_path / "archive", "--episodes", 1, "--out", tmp_path / "res3",
        "--controllers", "zero")
    assert (tmp_path / "res3" / "results.md").read_text() == \
        (tmp_path / "res2" / "results.md").read_text()
    text = readme.read_text()
    assert "old" not in text and md in text and text.startswith("intro") and \
        text.endswith("rest\n")
    # the suite evaluation is cached in the run folder
    assert list((runs / "ppo_s0").glob("suite_eval_v*_1.json"))


def test_results_refuses_a_page_without_its_markers_before_any_work(tmp_path, capsys):
    from airship_gym.benchmark.commands import results_main

    page = tmp_path / "FRONT.md"
    page.write_text("no markers here\n")
    assert results_main(["--runs", str(tmp_path / "none"), "--front", str(page)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"results: error: {page} is not a page with the <!-- front:begin -->")
    assert page.read_text() == "no markers here\n"


def test_learning_curves_on_different_evaluation_grids_are_aligned_by_step():
    """Runs evaluated on other steps (one resumed by an older train.py, off its grid) are
    averaged step by step, not index by index: results.py interpolates them onto one grid."""
    sys.path.insert(0, str(ROOT / "scripts"))
    from airship_gym.benchmark import results

    on_grid = (np.array([2e4, 4e4, 6e4, 8e4, 1e5]), np.array([0.0, 2.0, 4.0, 6.0, 8.0]))
    resumed = (np.array([2e4, 5e4, 7e4, 9e4]), np.array([0.0, 3.0, 5.0, 7.0]))
    t, Y = results.common_grid([on_grid, resumed])
    # the common range ends at the resumed run's last evaluation (9e4)
    assert t.tolist() == [2e4, 4e4, 6e4, 8e4]
    # 4e4 is 2/3 of the way from 2e4 to 5e4 on the resumed run: 2.0 (index by index: 3.0)
    np.testing.assert_allclose(Y[1], [0.0, 2.0, 4.0, 6.0])
    # the mean first exceeds 2.2 at 6e4 (index by index it would be 4e4: (2 + 3) / 2 > 2.2)
    assert results.first_above([on_grid, resumed], 2.2) == 60000
    assert results.first_above([on_grid, resumed], 9.0) is None


def test_a_row_of_seeds_from_two_hosts_names_both_with_their_wall_clock(tmp_path):
    """Seeds trained on different machines (one CPU model per host): the compute note names
    every host with its seeds and its own mean wall-clock, not the first seed's host alone."""
    sys.path.insert(0, str(ROOT / "scripts"))
    from airship_gym.benchmark import results

    runs = []
    for seed, cpu, secs in ((0, "CPU A", 600.0), (1, "CPU A", 900.0), (2, "CPU B", 300.0)):
        run = tmp_path / f"tqc_s{seed}"
        run.mkdir()
        (run / "meta.json").write_text(json.dumps({
            "seed": seed, "cpu": cpu, "machine": "x86_64, 2 cores", "train_seconds": secs,
            "timesteps": 1000, "threads": {"torch": 1, "numba": 1}}))
        runs.append(run)
    evals = [{"mean_return": r, "episodes": 1} for r in (1.0, 2.0, 3.0)]
    row = results.aggregate("tqc", runs, evals)
    assert row["train_minutes"] == pytest.approx(10.0)
    assert row["compute"] == (
        "10.0 min wall-clock per run (12.5 min on CPU A (x86_64, 2 cores, threads torch 1, "
        "numba 1) for seeds 0, 1; 5.0 min on CPU B (x86_64, 2 cores, threads torch 1, numba 1) "
        "for seed 2)")
    one = results.aggregate("tqc", runs[:2], evals[:2])
    assert one["compute"] == ("12.5 min wall-clock per run on CPU A (x86_64, 2 cores, threads "
                              "torch 1, numba 1)")


def test_performance_profile_legend_names_each_learners_line():
    """With three learners the legend names the three lines, in their colours (a list of
    names matched to the artists in drawing order named the confidence bands instead)."""
    import matplotlib.pyplot as plt

    sys.path.insert(0, str(ROOT / "scripts"))
    from airship_gym.benchmark import results

    fig = results.profile_figure({"Task-v0": {"ppo": [0.1, 0.3], "sac": [0.5, 0.6],
                                              "tqc": [0.8, 1.1]}})
    ax = fig.axes[0]
    leg = ax.get_legend()
    assert [t.get_text() for t in leg.get_texts()] == ["PPO", "SAC", "TQC"]
    lines = {ln.get_label(): ln.get_color() for ln in ax.lines}
    colours = [h.get_color() for h in leg.legend_handles]
    assert colours == [lines["PPO"], lines["SAC"], lines["TQC"]] and len(set(colours)) == 3
    plt.close(fig)


def test_evaluate_compares_several_policies(tmp_path):
    out = _in("evaluate", "--policy", "zero,pid", "--env", "FlexAirshipSpeed-v0",
               "--episodes", 1, "--json", "--out", tmp_path)
    res = json.loads(out)
    assert [r["policy"] for r in res["results"]] == ["zero", "pid"]
    assert res["results"][1]["mean_return"] > res["results"][0]["mean_return"]
    assert (tmp_path / "history.png").exists() and (tmp_path / "zero" / "episodes.csv").exists()
    lines = (tmp_path / "comparison.md").read_text().splitlines()
    assert sum(line.startswith("| ") for line in lines) == 3      # header and 2 rows


def test_the_comparison_table_prints_the_heading_error_in_the_degrees_info_gives():
    from airship_gym.benchmark.report import compare, comparison_table

    res = compare(["lqr"], "FlexAirshipHeading-v2", 1, split="validation")
    table = comparison_table(res)
    header, _, row = table.splitlines()
    cell = row.split(" | ")[header.split(" | ").index("RMS e_psi [deg]")]
    deg = res[0]["mean_rms_heading_error"]
    assert cell == f"{deg:.2f}"
    assert 0.5 < deg < 90.0      # a heading change of tens of degrees, tracked by the LQR


def test_search_table_from_trial_folders(demo_dir, tmp_path):
    """results --search: a Ray Tune search's trial folders, their sampled values and
    scores, best first, into search.md and the README's search markers; archived."""
    out, _ = demo_dir
    trials = tmp_path / "search" / "FlexAirshipPitch-v2"
    for trial, gamma in (("a0001", "0.99"), ("b0002", "0.995")):
        run = trials / f"ppo_s0_t{trial}"
        shutil.copytree(out / "ppo", run)
        cfg = json.loads((run / "config.json").read_text())
        cfg["args"]["set"] = f"gamma={gamma},policy_kwargs=dict(net_arch=[64, 64])"
        (run / "config.json").write_text(json.dumps(cfg))
    readme = tmp_path / "README.md"
    readme.write_text("a\n<!-- search:begin -->\nold\n<!-- search:end -->\nb\n")
    _results("--search", tmp_path / "search", "--runs", "", "--episodes", 1, "--out",
        tmp_path / "res", "--readme", readme, "--archive", tmp_path / "arch" / "runs")
    md = (tmp_path / "res" / "search.md").read_text()
    rows = [line for line in md.splitlines() if line.startswith("| ")]
    assert rows[0].startswith("| rank | gamma | policy_kwargs |")
    assert len(rows) == 3 and {r.split("|")[-2].strip() for r in rows[1:]} == {"a0001", "b0002"}
    assert "`0.995`" in md and "`dict(net_arch=[64, 64])`" in md and "2 trials" in md
    text = readme.read_text()
    assert "old" not in text and md in text and text.endswith("b\n")
    assert (tmp_path / "arch" / "search" / "FlexAirshipPitch-v2" / "ppo_s0_ta0001" /
            "config.json").exists()
    # no main tables were made (--runs "")
    assert not (tmp_path / "res" / "results.md").exists()


@pytest.mark.slow   # ~1.5 min: Ray starts twice (run by .ci/run after the default tests)
def test_ray_tune_sweep_writes_run_folders_and_skips_finished_ones(tmp_path):
    pytest.importorskip("ray.tune")
    args = ("--algos", "ppo", "--envs", "FlexAirshipSpeed-v0", "--seeds", "0,1",
            "--timesteps", 512, "--n_envs", 2, "--eval_freq", 512, "--root", tmp_path)
    out = _run("sweep.py", *args)
    for seed in (0, 1):
        run = tmp_path / "FlexAirshipSpeed-v0" / f"ppo_s{seed}"
        assert (run / "model.zip").exists() and (run / "meta.json").exists()
        assert json.loads((run / "meta.json").read_text())["threads"]["numba"] == 1
    done = [line for line in out.splitlines()
            if line.startswith("FlexAirshipSpeed-v0") and "eval_return" in line]
    assert len(done) == 2
    # the trials ran at normal priority (Ray's default worker niceness is 15)
    assert all("niceness 0" in line for line in done)
    stamp = (tmp_path / "FlexAirshipSpeed-v0" / "ppo_s0" / "model.zip").stat().st_mtime
    _run("sweep.py", *args)
    assert (tmp_path / "FlexAirshipSpeed-v0" / "ppo_s0" / "model.zip").stat().st_mtime == stamp


def test_results_refuse_a_run_from_a_dirty_tree_unless_told(demo_dir, tmp_path):
    """A published row comes from a commit: a run whose meta.json says git_dirty is named
    and refused (exit 2) before any evaluation; --allow_dirty tabulates it."""
    out, _ = demo_dir
    runs = tmp_path / "runs" / "FlexAirshipPitch-v2"
    for seed, dirty in ((0, False), (1, True)):
        run = shutil.copytree(out / "ppo", runs / f"ppo_s{seed}")
        meta = json.loads((run / "meta.json").read_text())
        (run / "meta.json").write_text(json.dumps(dict(meta, git_dirty=dirty)))
    _, err = run_script("results", "--runs", tmp_path / "runs", "--episodes", 1, "--out",
                        tmp_path / "res", expect=2)
    assert "uncommitted changes" in err and "ppo_s1" in err and "--allow_dirty" in err
    assert not (tmp_path / "res").exists()
    (runs / "ppo_s1" / "meta.json").write_text(
        (runs / "ppo_s0" / "meta.json").read_text())
    _in("results", "--runs", tmp_path / "runs", "--episodes", 1, "--out", tmp_path / "res",
        "--controllers", "zero", "--draft")
    assert "PPO (2 seeds)" in (tmp_path / "res" / "results.md").read_text()


def test_results_refuse_rows_below_the_protocol_unless_a_draft(demo_dir, tmp_path):
    """Two PPO seeds on one test episode, one of them with 3 validation episodes per
    training evaluation, is no published row: refused naming each shortfall before any
    evaluation; --draft tabulates it under a heading that says so, and results.json lists
    the same."""
    out, _ = demo_dir
    runs = tmp_path / "runs" / "FlexAirshipPitch-v2"
    for seed in (0, 1):
        shutil.copytree(out / "ppo", runs / f"ppo_s{seed}")
    cfg = json.loads((runs / "ppo_s1" / "config.json").read_text())
    assert cfg["args"]["eval_episodes"] >= 5
    cfg["args"]["eval_episodes"] = 3
    (runs / "ppo_s1" / "config.json").write_text(json.dumps(cfg))
    args = ("--runs", tmp_path / "runs", "--episodes", 1, "--controllers", "zero",
            "--allow_dirty")
    _, err = run_script("results", *args, "--out", tmp_path / "res", expect=2)
    assert "1 test episodes per seed (the protocol asks 20)" in err
    assert "FlexAirshipPitch-v2 ppo: 2 seeds (the protocol asks 10)" in err
    assert "fewer than 5 validation episodes per training evaluation in ppo_s1;" in err
    assert "--draft" in err and not (tmp_path / "res").exists()
    _in("results", *args, "--out", tmp_path / "res", "--draft")
    text = (tmp_path / "res" / "results.md").read_text()
    assert text.startswith("**Draft, not for publication: below the protocol's minimums: "
                           "1 test episodes per seed")
    draft = json.loads((tmp_path / "res" / "results.json").read_text())["draft"]
    assert len(draft) == 3 and "2 seeds (the protocol asks 10)" in draft[1]


def test_the_evaluation_runs_from_the_package_as_the_script_does(capsys):
    """``python -m airship_gym.benchmark evaluate`` (a fresh process, no repository path
    needed beyond the install) and ``airship-gym evaluate`` (in process) print the same
    numbers as the script; an unknown command is named."""
    args = ["--policy", "zero", "--env", "FlexAirshipSpeed-v2", "--episodes", "1", "--json",
            "--split", "validation"]
    r = subprocess.run([PY, "-m", "airship_gym.benchmark", "evaluate", *args],
                       capture_output=True, text=True, cwd="/", timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    a = json.loads(r.stdout)
    from airship_gym.cli import main

    capsys.readouterr()
    assert main(["evaluate", *args]) == 0
    b = json.loads(capsys.readouterr().out)
    assert a == b and a["split"] == "validation" and a["normalised_score"] == 0.0
    r = subprocess.run([PY, "-m", "airship_gym.benchmark", "evalute"], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 2 and "evaluate" in r.stderr
