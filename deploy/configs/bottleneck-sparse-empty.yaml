# Bottleneck, sparse reward, empty core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-sparse-empty
env:
  reward: sparse
model:
  core: empty
