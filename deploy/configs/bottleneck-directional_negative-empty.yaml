# Bottleneck, directional_negative reward, empty core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-directional_negative-empty
env:
  reward: directional_negative
model:
  core: empty
