# Bottleneck, sparse reward, srmt core, with shuffled minibatches: bottleneck-sparse-srmt.yaml
# with each PPO minibatch drawn from the whole batch (a fresh permutation every epoch) instead
# of one sixteenth of it in collection order, the only setting of the paper's it changes. At
# the paper's budget it solved the Bottleneck (CSR >= 0.95 at every length 3..30) on seeds
# 42..46, where the paper's settings fail seed 44 (docs/paper-runs.md, "Sparse SRMT on every
# seed").
base: bottleneck-sparse-srmt.yaml
experiment:
  name: bottleneck-sparse-srmt-shuffled
sampling:
  shuffle_minibatches: true
