# Tuning set on the training distribution: the 40 learn-to-follow training mazes (the maps
# SRMT-FlwrPlan trained on) with starts and goals drawn from seeds 1000 and 1001 (training used
# other seeds), 16/32/64 agents, lifelong (restart), 128 steps, as 02-mazes-lmapf.yaml runs.
# Used to choose the sampling temperature (docs/lmapf.md) without looking at the benchmark.
environment:
  collision_system: soft
  map_name:
    grid_search: [mazes-s0_wc8_od55, mazes-s1_wc3_od70, mazes-s2_wc8_od25, mazes-s3_wc6_od35, mazes-s4_wc3_od45, mazes-s5_wc6_od45, mazes-s6_wc8_od70, mazes-s7_wc4_od35, mazes-s8_wc3_od50, mazes-s9_wc5_od70, mazes-s10_wc6_od25, mazes-s11_wc5_od65, mazes-s12_wc5_od45, mazes-s13_wc4_od45, mazes-s14_wc2_od70, mazes-s15_wc3_od25, mazes-s16_wc4_od60, mazes-s17_wc6_od55, mazes-s18_wc3_od30, mazes-s19_wc7_od25, mazes-s20_wc7_od75, mazes-s21_wc3_od55, mazes-s22_wc3_od40, mazes-s23_wc8_od45, mazes-s24_wc7_od55, mazes-s25_wc5_od25, mazes-s26_wc7_od40, mazes-s27_wc7_od60, mazes-s28_wc2_od35, mazes-s29_wc6_od30, mazes-s30_wc6_od75, mazes-s31_wc2_od60, mazes-s32_wc2_od40, mazes-s33_wc5_od75, mazes-s34_wc6_od50, mazes-s35_wc8_od35, mazes-s36_wc4_od25, mazes-s37_wc7_od70, mazes-s38_wc5_od30, mazes-s39_wc2_od75]
  max_episode_steps: 128
  name: Environment
  num_agents:
    grid_search: [16, 32, 64]
  observation_type: POMAPF
  on_target: restart
  seed:
    grid_search: [1000, 1001]
