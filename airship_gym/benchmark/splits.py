"""The three seed splits of the benchmark, disjoint by construction.

* ``train``: every seed a learner's environments may be reset with (the training vector
  env resets airship ``i`` with ``seed + i``; later episodes draw from the env's own RNG).
* ``validation``: the episodes of training-time evaluation, best-model choice and every
  hyperparameter search.
* ``test``: the episodes of the published scores, and nothing else. Its seeds are those of
  the evaluation suite the earlier tables used (``SUITE_SEEDS``), so that archived
  evaluations and the references keep their numbers.

An episode is fixed by its seed: ``env.reset(seed=s)`` draws the start speed, commands and
wind from ``s`` alone, so episode ``i`` of a split meets every policy with the same flight.
"""

from __future__ import annotations

__all__ = ["MIN_SEEDS", "MIN_TEST_EPISODES", "MIN_VALIDATION_EPISODES", "SPLITS", "SPLIT_SIZE",
           "SUITE_VERSION", "check_training_seeds", "min_seeds", "seeds", "split_of"]

# bumped when a split's seeds change (the episode caches carry it in their names)
SUITE_VERSION = 1
SPLIT_SIZE = 100                     # episodes in the validation and the test split
# [start, stop) of each split; the train split takes every seed below the others
SPLITS = {"train": range(0, 10_000),
          "test": range(10_000, 10_000 + SPLIT_SIZE),
          "validation": range(20_000, 20_000 + SPLIT_SIZE)}


# The published rows' minimums: training seeds per row (off-policy learners, with their longer
# runs, and the PPO class: PPO, its residual and Lagrangian forms), test episodes per seed,
# validation episodes per training-time evaluation.
MIN_SEEDS = {"off_policy": 5, "on_policy": 10}
MIN_TEST_EPISODES = 20
MIN_VALIDATION_EPISODES = 5


def min_seeds(algo: str) -> int:
    """The training seeds a published row of ``algo`` needs (``MIN_SEEDS``); an sbx run's
    name (``tqc_jax``) counts as its algorithm's."""
    base = algo.removesuffix("_jax")
    return MIN_SEEDS["off_policy" if base in ("sac", "tqc", "crossq") else "on_policy"]


def seeds(split: str, episodes: int | None = None) -> tuple[int, ...]:
    """The first ``episodes`` seeds of the ``validation`` or ``test`` split (all of them
    without ``episodes``); ValueError naming the problem otherwise."""
    if split not in ("validation", "test"):
        raise ValueError(f"split must be 'validation' or 'test' (the train split is every "
                         f"seed a learner draws), got {split!r}")
    r = SPLITS[split]
    n = len(r) if episodes is None else episodes
    if not 1 <= n <= len(r):
        raise ValueError(f"episodes must be in 1..{len(r)} for the {split} split, got {n}")
    return tuple(r[:n])


def split_of(seed: int) -> str | None:
    """The split ``seed`` belongs to, or None (outside every split)."""
    for name, r in SPLITS.items():
        if seed in r:
            return name
    return None


def check_training_seeds(seed: int, n_envs: int) -> tuple[int, ...]:
    """The reset seeds of a training run's ``n_envs`` airships (``seed + i``); ValueError
    unless every one is in the train split (a learner never resets on a validation or test
    episode)."""
    out = tuple(int(seed) + i for i in range(int(n_envs)))
    bad = [s for s in out if split_of(s) != "train"]
    if bad:
        r = SPLITS["train"]
        raise ValueError(f"training seeds {seed}..{seed + n_envs - 1} leave the train split "
                         f"[{r.start}, {r.stop}) (seed {bad[0]} is "
                         f"{split_of(bad[0]) or 'outside every split'}): use --seed in "
                         f"0..{r.stop - n_envs}")
    return out
