# Bottleneck, sparse reward, gru core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-sparse-gru
env:
  reward: sparse
model:
  core: gru
