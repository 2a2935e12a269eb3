# Bottleneck, dense reward, srmt core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-dense-srmt
env:
  reward: dense
model:
  core: srmt
