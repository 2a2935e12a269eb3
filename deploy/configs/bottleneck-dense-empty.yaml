# Bottleneck, dense reward, empty core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-dense-empty
env:
  reward: dense
model:
  core: empty
