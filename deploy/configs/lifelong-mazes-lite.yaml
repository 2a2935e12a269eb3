# Lifelong MAPF on the 40 training mazes of learn-to-follow with a model small enough to train
# 2x10^7 agent-steps in a few hours on 2 CPU cores (the paper's LMAPF model, F=64 k=8 H=512,
# trains at about 250 samples/s here). 7x7 observations as Follower-lite; 64 agents per maze.
base: lifelong-mazes.yaml
experiment:
  name: lifelong-mazes-lite
  seed: 42
  train_for_env_steps: 20000000
sampling:
  rollout: 8
  recurrence: 8
  batch_size: 4096
  num_batches_per_epoch: 4
  num_epochs: 1
  max_policy_lag: 2
  num_workers: 2
  num_envs_per_worker: 4
  # The SGD step on both cores, in chunks of 64 rows that stay in cache, and each worker's
  # inference on both: about 2x the throughput of one thread each (docs/training.md
  # "Throughput").
  learner_threads: 2
  learner_chunk_rows: 64
  inference_threads: 2
env:
  obs_radius: 3
  max_episode_steps: 256
model:
  preset: lifelong
  core: srmt
  num_filters: 16
  num_res_blocks: 2
  hidden_size: 64
  num_heads: 4
