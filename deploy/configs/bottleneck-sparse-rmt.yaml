# Bottleneck, sparse reward, rmt core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-sparse-rmt
env:
  reward: sparse
model:
  core: rmt
