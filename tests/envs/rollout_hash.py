"""Seeded rollouts of every -v1 environment id and of the native vector env, reduced to
one sha256 per run: a change to the code must keep them bit-identical.

``python -m tests.envs.rollout_hash --write`` stores the hashes in
``data/rollout_hashes.json`` and copies the added-mass cache entries the runs
read into ``data/added_mass_snapshot/``. The test (``test_rollout_hash.py``) runs the same
rollouts with an added-mass cache holding only those entries, so a fresh clone compares the
same bits (a fresh BEM solve differs in its last bits, see ``test_v0_reproducible.py``).

The bits also depend on the kind of CPU: NumPy picks its float64 math kernels by instruction
set, so a host without AVX-512 computes the mode shapes one ulp off now and then, which gives
another added-mass cache key (a BEM solve of its own) and other rollout bits. The file holds
one set per kind of host: ``hashes`` and ``added_mass_entries`` from the host the hashes were
first written on (an Intel Xeon), and ``other_hosts``, each written with
``--write-other LABEL`` on another host and checked there against what the code that wrote
the first set gives on that host (its label says so); the test accepts a rollout
that matches any one set, with the entries of all sets in its cache. The test run computes in
the benchmark's portable numerics (``tests/conftest.py``, ``airship_gym.numerics``), i.e. as
a host without AVX-512, so the AVX2 set is the one it matches on every x86-64 host; the first
set serves a test run with ``AIRSHIP_GYM_NUMERICS=native`` on a Xeon like the one that wrote
it.

What a hash covers, per step: the observation bytes (float32), the reward (float64), the
terminated/truncated flags and the info values of ``INFO_KEYS`` (float64); per reset, the
first observation."""

from __future__ import annotations

import hashlib
import json
import shutil
import sys
from pathlib import Path

import numpy as np

DATA = Path(__file__).parent / "data"
STORED = DATA / "rollout_hashes.json"
ENTRIES = DATA / "added_mass_snapshot"

INFO_KEYS = ("reward_tracking", "reward_effort", "reward_rate", "reward_load", "reward_failure",
             "load_ratio", "load_station", "cost", "airspeed", "altitude")
STEPS = 240                 # control steps per single-env run (0.1 s each: 24 s, resets included)
VEC_ENVS, VEC_STEPS = 3, 120


def _digest(h, *arrays) -> None:
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())


def _rollout_hash(env, reset_seed: int, action_seed: int, steps: int, reset_on_end: bool):
    """sha256 over a seeded random-action rollout (module docstring); ``reset_on_end``: reset
    the (single) env after an episode ends (the vector env resets its rows itself)."""
    rng = np.random.default_rng(action_seed)
    h = hashlib.sha256()
    obs, _ = env.reset(seed=reset_seed)
    _digest(h, np.asarray(obs, np.float32))
    for _ in range(steps):
        a = rng.uniform(-0.6, 0.6, env.action_space.shape).astype(np.float32)
        obs, r, te, tr, info = env.step(a)
        _digest(h, np.asarray(obs, np.float32), np.asarray(r, np.float64), np.asarray(te),
                np.asarray(tr), np.array([info[k] for k in INFO_KEYS], np.float64))
        if reset_on_end and (te or tr):
            obs, _ = env.reset()
            _digest(h, np.asarray(obs, np.float32))
    env.close()
    return h.hexdigest()


def single_env_hash(env_id: str) -> str:
    import gymnasium as gym

    return _rollout_hash(gym.make(env_id), 5, 11, STEPS, reset_on_end=True)


def vector_env_hash(env_id: str = "FlexAirship-v1") -> str:
    import gymnasium as gym

    envs = gym.make_vec(env_id, num_envs=VEC_ENVS, vectorization_mode="vector_entry_point")
    return _rollout_hash(envs, 21, 13, VEC_STEPS, reset_on_end=False)


def all_hashes() -> dict[str, str]:
    import airship_gym  # noqa: F401  (registers the ids)
    from airship_gym.envs import V1_ENV_IDS

    # the -v1 ids, whose reward and physics the hashes pin (the -v2 reward is the same code
    # with reward_version=2)
    out = {i: single_env_hash(i) for i in V1_ENV_IDS}
    out["vector:FlexAirship-v1"] = vector_env_hash()
    return out


def reference_sets(stored: dict) -> list[dict]:
    """Every stored set (module docstring): ``{"hashes", "added_mass_entries"}``, the first
    host's first."""
    first = {"hashes": stored["hashes"], "added_mass_entries": stored["added_mass_entries"]}
    return [first, *stored.get("other_hosts", [])]


def write(other: str | None = None) -> None:
    """Run the rollouts with an empty added-mass cache (the BEM is solved afresh) and store the
    hashes and the entries the runs wrote: as the first set, or (``other``: a label naming the
    host) as one of ``other_hosts``, keeping the rest of the file."""
    import os
    import tempfile

    stored = json.loads(STORED.read_text()) if STORED.exists() else {}
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["AIRSHIP_GYM_CACHE"] = tmp
        hashes = all_hashes()
        used = sorted((Path(tmp) / "added_mass").glob("added_mass_*.npz"))
        assert used, "the rollouts wrote no added-mass entry"
        if other is None and ENTRIES.exists():
            shutil.rmtree(ENTRIES)
        ENTRIES.mkdir(parents=True, exist_ok=True)
        for p in used:
            shutil.copy2(p, ENTRIES / p.name)
    names = [p.name for p in used]
    if other is None:
        stored = {"hashes": hashes, "added_mass_entries": names}
    else:
        rest = [s for s in stored.get("other_hosts", []) if s.get("host") != other]
        stored["other_hosts"] = [*rest, {"host": other, "hashes": hashes,
                                         "added_mass_entries": names}]
    STORED.write_text(json.dumps(stored, indent=1) + "\n")
    print(json.dumps(hashes, indent=1))


if __name__ == "__main__":
    if sys.argv[1:2] == ["--write"] and len(sys.argv) == 2:
        write()
    elif sys.argv[1:2] == ["--write-other"] and len(sys.argv) == 3:
        write(sys.argv[2])
    else:
        sys.exit("usage: python -m tests.envs.rollout_hash --write | --write-other LABEL")
