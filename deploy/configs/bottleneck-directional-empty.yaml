# Bottleneck, directional reward, empty core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-directional-empty
env:
  reward: directional
model:
  core: empty
