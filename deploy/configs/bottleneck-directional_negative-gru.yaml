# Bottleneck, directional_negative reward, gru core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-directional_negative-gru
env:
  reward: directional_negative
model:
  core: gru
