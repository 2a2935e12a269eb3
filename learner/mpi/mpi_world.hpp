// The learner over several processes: MPI as the transport of data-parallel training's
// collectives (learner/trainer/data_parallel.hpp). A command calls MpiWorld::FromEnvironment
// first; started by mpirun (or srun) with more than one rank, rank 0 is the learner and the
// other ranks follow it (RunLearnerFollower); started any other way nothing of MPI is touched.
#pragma once

#include <memory>
#include <optional>

#include "learner/trainer/data_parallel.hpp"

namespace srmt::learner {

class MpiWorld {
 public:
  // Initialises MPI when the environment shows an MPI launcher (OpenMPI's mpirun, PMIx or PMI,
  // as srun sets them); nullptr otherwise.
  static std::unique_ptr<MpiWorld> FromEnvironment();
  MpiWorld(const MpiWorld&) = delete;
  MpiWorld& operator=(const MpiWorld&) = delete;
  ~MpiWorld();  // MPI_Finalize

  int rank() const;
  int size() const;
  // The collectives over MPI_COMM_WORLD.
  DataParallel& parallel();
  // Ends every rank of the job (one rank's error would leave the others inside a collective).
  [[noreturn]] void Abort(int code);

 private:
  MpiWorld();
  std::unique_ptr<DataParallel> parallel_;
};

// A learner command's ranks > 0 under mpirun: take rank 0's config, threads and workers per
// rank (ShareRun), train as rank 0 says until it ends (RunLearnerFollower), write nothing.
// Returns the exit code; an error is printed and aborts the whole job.
int FollowRankZero(MpiWorld& world, const char* command);

// A training command's start under mpirun with several ranks: rank 0 is the run (the fleet,
// run folder and checkpoints are its); the others share its training only. Sets `world` (null
// without a launcher) and returns nullopt for the process that goes on as the run, or the exit
// status a rank > 0 (after following rank 0) or a failed MPI start ends with.
std::optional<int> JoinMpiRanks(std::unique_ptr<MpiWorld>& world, const char* command);

}  // namespace srmt::learner
