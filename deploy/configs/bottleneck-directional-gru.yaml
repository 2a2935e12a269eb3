# Bottleneck, directional reward, gru core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-directional-gru
env:
  reward: directional
model:
  core: gru
