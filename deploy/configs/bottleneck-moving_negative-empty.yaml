# Bottleneck, moving_negative reward, empty core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-moving_negative-empty
env:
  reward: moving_negative
model:
  core: empty
