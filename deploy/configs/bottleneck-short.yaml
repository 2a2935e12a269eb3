# The default run (deploy/launch-local.sh without --paper) and the learning tests: the
# Bottleneck with corridors 3..8 instead of the paper's 3..30, small batches, 1.6M agent-steps
# (40-45 s on 2 cores), seed 1. It solves the training lengths (CSR >= 0.95 at
# every length) on 10 of 10 seeds; docs/training.md has the measurement and its command.
#
# Two keys differ from the paper's setup for the short budget, and why (docs/training.md):
# - ppo.exploration_loss_coeff 0.05 (the paper: 0.0156). With 0.0156 the adaptive-KL rate climbs
#   to its cap (0.01) within 12 updates and the policy turns nearly deterministic (entropy 0.1)
#   in under a million steps; half the seeds freeze into both agents entering the corridor,
#   which blocks both (CSR 0 on seeds 4 and 6, 5 of 10 solved). More entropy keeps the agents
#   trying the other order long enough to find that one must wait.
# - experiment.train_for_env_steps 1.6M (was 1.2M): with more exploration the slowest seeds find
#   the rule later (seed 4 reached training CSR 0.97 only at 1.2M).
base: bottleneck-directional-srmt.yaml
experiment:
  name: bottleneck-short
  seed: 1
  train_for_env_steps: 1600000
ppo:
  exploration_loss_coeff: 0.05
sampling:
  batch_size: 2048
  num_batches_per_epoch: 4
  num_workers: 2
  num_envs_per_worker: 32
  shuffle_minibatches: true
env:
  bottleneck_min_length: 3
  bottleneck_max_length: 8
