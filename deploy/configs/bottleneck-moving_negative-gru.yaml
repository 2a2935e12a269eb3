# Bottleneck, moving_negative reward, gru core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-moving_negative-gru
env:
  reward: moving_negative
model:
  core: gru
