# SRMT-FlwrPlan twin of lifelong-mazes-lite.yaml: the observation's path channel and the
# path-following reward come from Follower's planner (static penalties, counts of agents seen,
# reset on a new goal) instead of shortest paths.
base: lifelong-mazes-lite.yaml
experiment:
  name: lifelong-mazes-lite-flwrplan
env:
  path_planner: follower
  follower_static_cost: true
  follower_dynamic_cost: true
  follower_reset_dynamic_cost: true
