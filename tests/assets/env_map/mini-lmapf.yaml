# A small LMAPF-style config: grid_search num_agents and obs_radius, seeds from the scenarios.
algorithms:
  Follower:
    name: Follower
environment:
  collision_system: soft
  map_name:
    grid_search: [corner, line]
  max_episode_steps: 32
  name: Environment
  num_agents:
    grid_search: [1, 3]
  obs_radius:
    grid_search: [2, 5]
  on_target: restart
  seed:
    grid_search: [0, 1]
scenarios:
  Scenario-0:
    agents_xy: [[0, 0], [2, 3]]
    map_name: corner
    seed: 7
    targets_xy: [[[2, 0], [0, 3], [1, 0]], [[0, 0]]]
  Scenario-1:
    agents_xy: [[0, 4], [0, 0]]
    map_name: line
    seed: 8
    targets_xy: [[[0, 1]], [[0, 2], [0, 3]]]
