# SAC hyperparameters in the rl-baselines3-zoo format (keyed by env id); floats written so
# that PyYAML reads numbers (1.0e-4, not 1e-4). Starting points from the zoo's continuous-
# control defaults, not tuned here.
FlexAirship-v0: &sac_default
  n_envs: 4
  n_timesteps: 3.0e+5
  policy: MlpPolicy
  learning_rate: 3.0e-4
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  normalize: true
FlexAirshipPitch-v0: *sac_default
FlexAirshipHeading-v0: *sac_default
FlexAirshipSpeed-v0: *sac_default
FlexAirshipGust-v0: *sac_default
