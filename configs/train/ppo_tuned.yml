# PPO on the gust task with the pick of the issue-16 Ray Tune search (README "Hyperparameter
# search"; docs/results/search.md): 16 draws of gamma, normalize, ent_coef and the policy's
# network / initial action noise, 2e5 steps each, seed 0, ranked by the normalised score on
# 20 suite episodes. The top trial (0.60; the next 0.59, 0.57: one seed each, so the ranking
# among them is within the noise) changed two settings from configs/train/ppo.yml:
# ent_coef 0.001 (was 0) and log_std_init -1 (initial action std 0.37 instead of 1).
FlexAirshipGust-v2:
  n_envs: 16
  n_timesteps: 5.0e+5
  policy: MlpPolicy
  n_steps: 256
  batch_size: 256
  gae_lambda: 0.95
  gamma: 0.99
  n_epochs: 10
  ent_coef: 0.001
  learning_rate: 3.0e-4
  clip_range: 0.2
  normalize: true
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"
