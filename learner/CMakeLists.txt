# The learner: PPO learning core (model-independent), the PPO learner over trajectory chunks
# with the in-process training loop and srmt_train (trainer/), and srmt_eval (eval/).
add_subdirectory(core)
add_subdirectory(trainer)
add_subdirectory(eval)
