# Bottleneck, moving_negative reward, attention core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-moving_negative-attention
env:
  reward: moving_negative
model:
  core: attention
