# The learner: PPO learning core (model-independent), the PPO learner over trajectory chunks
# and its loop (trainer/), srmt_train and srmt_bc (trainer/cli/, trainer/), the seam over DDS
# with chunk validation (dds/), data-parallel training over MPI (mpi/), the srmt_learner
# process (fleet/) and srmt_monitor (monitor/).
add_subdirectory(core)
add_subdirectory(trainer)
add_subdirectory(dds)
add_subdirectory(mpi)
add_subdirectory(fleet)
add_subdirectory(monitor)
