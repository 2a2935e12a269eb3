# Bottleneck, directional_negative reward, attention core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-directional_negative-attention
env:
  reward: directional_negative
model:
  core: attention
