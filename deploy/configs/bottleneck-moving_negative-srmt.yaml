# Bottleneck, moving_negative reward, srmt core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-moving_negative-srmt
env:
  reward: moving_negative
model:
  core: srmt
