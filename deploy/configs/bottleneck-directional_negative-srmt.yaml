# Bottleneck, directional_negative reward, srmt core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-directional_negative-srmt
env:
  reward: directional_negative
model:
  core: srmt
