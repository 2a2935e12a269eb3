# Bottleneck, dense reward, rmt core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-dense-rmt
env:
  reward: dense
model:
  core: rmt
