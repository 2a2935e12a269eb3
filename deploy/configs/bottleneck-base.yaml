# Bottleneck MAPF training (paper Sec. 4.1; Table 1 "MAPF (all models)"; reference
# Aloriosa/srmt srmt/training_config.py ExperimentBtlnck). The per-run files
# bottleneck-<reward>-<core>.yaml name this file as their base and set reward and core.
experiment:
  name: bottleneck-sparse-srmt
  seed: 42
  train_for_env_steps: 20000000
ppo:
  gamma: 0.9716
  gae_lambda: 0.95
  ppo_clip_ratio: 0.2
  ppo_clip_value: 1.0
  value_loss_coeff: 0.5
  exploration_loss_coeff: 0.0156
  normalize_returns: false
  value_bootstrap: true
optimizer:
  optimizer: adam
  learning_rate: 0.00013
  lr_schedule: kl_adaptive_minibatch
  lr_schedule_kl_threshold: 0.008
  adam_eps: 1.0e-6
  max_grad_norm: 4.0
sampling:
  rollout: 8
  recurrence: 1
  batch_size: 16384
  num_batches_per_epoch: 16
  num_epochs: 1
  max_policy_lag: 1
  num_workers: 4
  num_envs_per_worker: 4
env:
  map_source: bottleneck
  bottleneck_min_length: 3
  bottleneck_max_length: 30
  num_agents: 2
  obs_radius: 2
  collision_system: block_both
  on_target: finish
  reward: sparse
  max_episode_steps: 512
model:
  preset: bottleneck
  core: srmt
