# TQC (sb3-contrib; Kuznetsov et al. 2020, truncated quantile critics) in the
# rl-baselines3-zoo format (keyed by env id); floats written so that PyYAML reads numbers.
# Starting point: the zoo's TQC settings for continuous control (learning rate, batch, tau,
# gamma, 25 quantiles, 2 dropped per net, 2 critics) with the CPU changes of sac.yml: a
# [64, 64] network, 4 airships, 2 gradient steps per step of the 4 (0.5 updates per
# transition), observations normalised, rewards not.
FlexAirshipGust-v2: &tqc_default
  n_envs: 4
  n_timesteps: 1.0e+5
  policy: MlpPolicy
  policy_kwargs: "dict(net_arch=[64, 64], n_critics=2, n_quantiles=25)"
  top_quantiles_to_drop_per_net: 2
  learning_rate: 3.0e-4
  buffer_size: 100000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 2
  normalize: "{'norm_obs': True, 'norm_reward': False}"
FlexAirshipPitch-v2: *tqc_default
FlexAirshipHeading-v2: *tqc_default
FlexAirshipSpeed-v2: *tqc_default
FlexAirshipGust-v3: *tqc_default
FlexAirship-v2:
  <<: *tqc_default
  n_timesteps: 3.0e+5
