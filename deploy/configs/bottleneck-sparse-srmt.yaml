# Bottleneck, sparse reward, srmt core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-sparse-srmt
env:
  reward: sparse
model:
  core: srmt
