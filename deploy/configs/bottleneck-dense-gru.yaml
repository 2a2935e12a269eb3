# Bottleneck, dense reward, gru core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-dense-gru
env:
  reward: dense
model:
  core: gru
