# Lifelong MAPF on the 40 training mazes of learn-to-follow (paper Sec. 4.2; Table 1 "SRMT
# LMAPF"; reference Aloriosa/srmt srmt/training_config.py Experiment/EnvironmentMazes).
# env.map_list is relative to the data folder (data/ in the repository).
experiment:
  name: lifelong-mazes-srmt
  seed: 42
  train_for_env_steps: 1000000000
ppo:
  gamma: 0.9756
  gae_lambda: 0.95
  ppo_clip_ratio: 0.2
  ppo_clip_value: 1.0
  value_loss_coeff: 0.5
  exploration_loss_coeff: 0.023
  normalize_returns: false
  value_bootstrap: true
optimizer:
  optimizer: adam
  learning_rate: 0.00022
  lr_schedule: constant
  adam_eps: 1.0e-6
  max_grad_norm: 4.0
sampling:
  rollout: 8
  recurrence: 8
  batch_size: 16384
  num_batches_per_epoch: 16
  num_epochs: 1
  max_policy_lag: 1
  num_workers: 8
  num_envs_per_worker: 4
env:
  map_source: map_list
  map_list: learn-to-follow/training-maps.yaml
  map_name_pattern: "mazes-.+"
  num_agents: 64
  obs_radius: 5
  collision_system: soft
  on_target: restart
  reward: lifelong_path
  max_episode_steps: 512
model:
  preset: lifelong
  core: srmt
