"""Adapter from the native vector environment to Stable-Baselines3's ``VecEnv``.

SB3 does not take a Gymnasium ``VectorEnv``. :class:`SB3VecEnv` drives a
:class:`~airship_gym.envs.vector.FlexAirshipVectorEnv` in same-step autoreset mode and
translates its results into SB3's form: ``dones = terminated | truncated``, a list of info
dicts, ``info["terminal_observation"]`` for a finished episode and
``info["TimeLimit.truncated"]`` (as SB3's ``DummyVecEnv`` does). Needs the ``[train]`` extra.

    from airship_gym.envs.sb3 import make_sb3_vec_env
    venv = make_sb3_vec_env("FlexAirship-v2", num_envs=16, seed=0)
    model = stable_baselines3.PPO("MlpPolicy", venv)
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from airship_gym.envs.vector import FlexAirshipVectorEnv

__all__ = ["SB3VecEnv", "make_sb3_vec_env"]


class SB3VecEnv(VecEnv):
    def __init__(self, venv: FlexAirshipVectorEnv):
        if venv.autoreset_mode.name != "SAME_STEP":
            raise ValueError("SB3VecEnv needs the vector env in autoreset_mode='same_step'")
        self.venv = venv
        super().__init__(venv.num_envs, venv.single_observation_space,
                         venv.single_action_space)
        self._actions = None

    def reset(self):
        seeds = None if all(s is None for s in self._seeds) else [
            s if s is not None else int(np.random.randint(2 ** 31)) for s in self._seeds]
        obs, info = self.venv.reset(seed=seeds)
        self._reset_seeds()
        self.reset_infos = [{k: info[k][i] for k in info if not k.startswith("_")}
                            for i in range(self.num_envs)]
        return obs

    def step_async(self, actions):
        self._actions = np.asarray(actions)

    def step_wait(self):
        obs, rew, term, trunc, info = self.venv.step(self._actions)
        B = self.num_envs
        infos = [{} for _ in range(B)]
        for k, v in info.items():
            if k.startswith("_") or k in ("final_obs", "final_info"):
                continue
            mask = info.get("_" + k)
            for i in range(B):
                if mask is None or mask[i]:
                    infos[i][k] = v[i]
        done = term | trunc
        for i in np.flatnonzero(done):
            infos[i]["terminal_observation"] = info["final_obs"][i]
            infos[i]["TimeLimit.truncated"] = bool(trunc[i] and not term[i])
        return obs, rew.astype(np.float32), done, infos

    def close(self):
        self.venv.close()

    def get_attr(self, attr_name, indices=None):
        return [getattr(self.venv, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None):
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        fn = getattr(self.venv, method_name)
        return [fn(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]

    def get_images(self):
        frames = self.venv.render()
        return list(frames) if frames is not None else [None] * self.num_envs


def make_sb3_vec_env(env_id: str = "FlexAirship-v2", num_envs: int = 8, seed: int | None = None,
                     **kwargs) -> SB3VecEnv:
    """The native vector env of ``env_id`` (kwargs as for ``gymnasium.make_vec``) wrapped for
    SB3; ``seed`` seeds airship i with seed + i at the first reset."""
    import gymnasium as gym

    venv = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point",
                        autoreset_mode="same_step", **kwargs)
    env = SB3VecEnv(venv)
    if seed is not None:
        env.seed(seed)
    return env
