# A valid config with anchors and aliases (the fuzz seed for nested aliases).
experiment:
  seed: &three 3
sampling:
  num_workers: *three
  rollout: &eight 8
model:
  preset: bottleneck
ppo: &ppo
  gamma: 0.99
