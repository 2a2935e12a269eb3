# Bottleneck, directional reward, attention core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-directional-attention
env:
  reward: directional
model:
  core: attention
