# Bottleneck, sparse reward, attention core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-sparse-attention
env:
  reward: sparse
model:
  core: attention
