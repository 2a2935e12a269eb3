# A small MAPF-style config without scenarios: starts come from the seeds.
environment:
  collision_system: priority
  map_name:
    grid_search: [corner, line]
  num_agents: 2
  on_target: nothing
  seed:
    grid_search: [3, 4, 5]
