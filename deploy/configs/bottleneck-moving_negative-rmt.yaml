# Bottleneck, moving_negative reward, rmt core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-moving_negative-rmt
env:
  reward: moving_negative
model:
  core: rmt
