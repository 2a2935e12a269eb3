# Bottleneck, directional reward, rmt core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-directional-rmt
env:
  reward: directional
model:
  core: rmt
