# Tests of learner/: the PPO core (core/) and the learner with its loop and srmt_train (trainer/).
add_subdirectory(core)
add_subdirectory(trainer)
