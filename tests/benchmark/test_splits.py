"""The seed splits are disjoint, training never resets on a validation or test episode, and
the training-time evaluation flies the validation episodes, the same ones every time."""

import gymnasium as gym
import pytest

import airship_gym  # noqa: F401
from airship_gym.benchmark import SPLITS, seeds, split_of
from airship_gym.benchmark.splits import check_training_seeds
from airship_gym.benchmark.training import SplitSeeds


def test_the_three_splits_are_disjoint():
    names = list(SPLITS)
    assert names == ["train", "test", "validation"]
    sets = {n: set(SPLITS[n]) for n in names}
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            assert not sets[a] & sets[b], (a, b)
    assert len(seeds("test")) == len(seeds("validation")) == 100
    assert seeds("test", 3) == (10_000, 10_001, 10_002)       # the earlier suite's seeds
    assert all(split_of(s) == "validation" for s in seeds("validation"))
    assert split_of(-1) is None and split_of(10_500) is None


def test_seeds_name_what_is_wrong():
    with pytest.raises(ValueError, match="train split is every seed"):
        seeds("train", 5)
    with pytest.raises(ValueError, match=r"episodes must be in 1\.\.100"):
        seeds("test", 101)
    with pytest.raises(ValueError, match="split must be"):
        seeds("tset")


def test_training_seeds_stay_in_the_train_split():
    assert check_training_seeds(0, 4) == (0, 1, 2, 3)
    assert check_training_seeds(9_996, 4)[-1] == 9_999
    for seed, n in ((9_997, 4), (10_000, 1), (20_001, 8), (-1, 1)):
        with pytest.raises(ValueError, match="leave the train split"):
            check_training_seeds(seed, n)


def test_the_evaluation_env_replays_the_validation_episodes():
    env = SplitSeeds(gym.make("FlexAirshipSpeed-v2", episode_seconds=0.2), seeds("validation", 3))
    starts = []
    for _ in range(2):
        env.restart_split()
        for _ in range(4):          # one more reset than episodes, as SB3's autoreset makes
            obs, _ = env.reset(seed=10_000)     # a caller's seed is ignored
            starts.append(obs.copy())
    assert env.seeds_used() == [20_000, 20_001, 20_002, 20_000] * 2
    assert (starts[0] == starts[4]).all() and not (starts[0] == starts[1]).all()
    ref, _ = gym.make("FlexAirshipSpeed-v2", episode_seconds=0.2).reset(seed=20_001)
    assert (starts[1] == ref).all()


def test_training_refuses_seeds_outside_the_train_split(tmp_path):
    from _inprocess import run_script

    _, err = run_script("train", "--env", "FlexAirshipSpeed-v2", "--seed", "10000",
                        "--n_envs", "2", "--out", tmp_path / "run", expect=2)
    assert "leave the train split" in err and "is test" in err
    assert not (tmp_path / "run").exists()


def test_training_resets_on_train_seeds_and_evaluates_on_validation_episodes(tmp_path,
                                                                             monkeypatch):
    """A small PPO run, in process: the training airships' first resets use the run's seeds
    (train split) and every reset of the evaluation env is a validation episode, the same
    ones at each evaluation."""
    from _inprocess import run_script

    used = []
    real_reset = SplitSeeds.reset

    def reset(self, *, seed=None, options=None):
        out = real_reset(self, seed=seed, options=options)
        used.append(self.used[-1])
        return out

    monkeypatch.setattr(SplitSeeds, "reset", reset)
    seeded = []
    import airship_gym.envs.sb3 as sb3mod  # train() imports it from there when it runs

    orig = sb3mod.make_sb3_vec_env

    def make(*a, **k):
        seeded.append(k.get("seed"))
        return orig(*a, **k)

    monkeypatch.setattr(sb3mod, "make_sb3_vec_env", make)
    run_script("train", "--algo", "ppo", "--env", "FlexAirshipSpeed-v2", "--seed", "7",
               "--timesteps", "256", "--n_envs", "2", "--eval_freq", "128", "--eval_episodes",
               "2", "--checkpoint_freq", "256", "--set",
               "n_steps=64,batch_size=64,env_kwargs=dict(episode_seconds=1.0)",
               "--out", tmp_path / "run")
    assert seeded == [7]
    assert used and all(split_of(s) == "validation" for s in used)
    # two evaluations of 2 episodes: each starts again at the first validation episode
    assert used[0] == 20_000 and used.count(20_000) >= 2 and set(used) <= {20_000, 20_001,
                                                                           20_002}
