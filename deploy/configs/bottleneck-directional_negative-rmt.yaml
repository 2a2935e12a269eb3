# Bottleneck, directional_negative reward, rmt core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-directional_negative-rmt
env:
  reward: directional_negative
model:
  core: rmt
