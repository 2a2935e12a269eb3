# The learner: PPO learning core (model-independent), the PPO learner over trajectory chunks
# with the in-process training loop and srmt_train (trainer/), srmt_eval (eval/), the seam
# over DDS with chunk validation (dds/), the srmt_learner process (fleet/) and srmt_monitor
# (monitor/).
add_subdirectory(core)
add_subdirectory(trainer)
add_subdirectory(eval)
add_subdirectory(dds)
add_subdirectory(fleet)
add_subdirectory(monitor)
