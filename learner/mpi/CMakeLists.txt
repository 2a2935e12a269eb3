# The data-parallel learner's collectives over MPI (Debian's OpenMPI): srmt_train and
# srmt_learner started by mpirun (or srun) train one model over several processes and hosts.
# The C API from C++ (the deprecated MPI C++ bindings skipped).
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI REQUIRED COMPONENTS CXX)
add_library(srmt_learner_mpi STATIC mpi_world.cpp)
target_include_directories(srmt_learner_mpi PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_learner_mpi PUBLIC srmt_trainer PRIVATE MPI::MPI_CXX fmt::fmt
                      srmt_warnings)
