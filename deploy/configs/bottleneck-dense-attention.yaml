# Bottleneck, dense reward, attention core: bottleneck-base.yaml with these two keys.
base: bottleneck-base.yaml
experiment:
  name: bottleneck-dense-attention
env:
  reward: dense
model:
  core: attention
