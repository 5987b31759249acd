# CrossQ (sb3-contrib, the PyTorch port; Bhatt et al. 2024: batch-normalised critics, no
# target networks, one update per transition) in the rl-baselines3-zoo format. Starting
# point: sb3-contrib's defaults (learning rate 1e-3, batch 256, critic [1024, 1024] with
# batch renormalisation, policy_delay 3) with the CPU change of sac.yml and tqc.yml: 4
# airships. The default 1024-wide critic is kept: CrossQ's sample efficiency rests on it
# (Bhatt et al., Sec. 4); its cost per update on this CPU is in the README's results.
FlexAirshipGust-v2: &crossq_default
  n_envs: 4
  n_timesteps: 1.0e+5
  policy: MlpPolicy
  learning_rate: 1.0e-3
  buffer_size: 100000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.99
  train_freq: 1
  gradient_steps: 4
  normalize: "{'norm_obs': True, 'norm_reward': False}"
FlexAirshipPitch-v2: *crossq_default
FlexAirshipHeading-v2: *crossq_default
FlexAirshipGust-v3: *crossq_default
FlexAirshipSpeed-v2: *crossq_default
FlexAirship-v2:
  <<: *crossq_default
  n_timesteps: 3.0e+5
