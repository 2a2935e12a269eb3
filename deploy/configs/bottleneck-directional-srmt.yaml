# Bottleneck, directional reward, srmt core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-directional-srmt
env:
  reward: directional
model:
  core: srmt
