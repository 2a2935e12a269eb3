# The learner: PPO learning core (model-independent) and, later, the learner process.
add_subdirectory(core)
