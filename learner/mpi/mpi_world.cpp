// MpiWorld: DataParallel over MPI_COMM_WORLD (OpenMPI 4.1 in Debian).

#include "learner/mpi/mpi_world.hpp"

#include <fmt/format.h>
#include <mpi.h>

#include <algorithm>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "common/nn/tensor.hpp"
#include "learner/trainer/learner_loop.hpp"

namespace srmt::learner {
namespace {

// MPI counts are int: large buffers go in pieces of at most this many elements.
constexpr int64_t kPiece = int64_t(1) << 28;

void Check(int code, const char* what) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING];
  int n = 0;
  MPI_Error_string(code, text, &n);
  throw std::runtime_error(fmt::format("MPI {}: {}", what, std::string(text, size_t(n))));
}

template <typename F>
void InPieces(int64_t n, F&& f) {
  for (int64_t at = 0; at < n; at += kPiece) f(at, int(std::min(kPiece, n - at)));
}

class MpiDataParallel : public DataParallel {
 public:
  MpiDataParallel() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  void Broadcast(std::vector<uint8_t>& bytes) override {
    uint64_t n = bytes.size();
    Check(MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD), "broadcast");
    if (rank_ != 0) bytes.resize(size_t(n));
    InPieces(int64_t(n), [&](int64_t at, int count) {
      Check(MPI_Bcast(bytes.data() + at, count, MPI_BYTE, 0, MPI_COMM_WORLD), "broadcast");
    });
  }

  std::vector<std::vector<uint8_t>> AllGather(const std::vector<uint8_t>& bytes) override {
    // Small messages (worker counts, loss sums, digests): one Allgatherv.
    if (bytes.size() > size_t(kPiece)) throw std::invalid_argument("AllGather: too large");
    const int mine = int(bytes.size());
    std::vector<int> counts(static_cast<size_t>(size_)), offsets(static_cast<size_t>(size_));
    Check(MPI_Allgather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD),
          "all-gather");
    int64_t total = 0;
    for (int r = 0; r < size_; ++r) {
      offsets[size_t(r)] = int(total);
      total += counts[size_t(r)];
    }
    if (total > kPiece) throw std::invalid_argument("AllGather: too large");
    std::vector<uint8_t> all(static_cast<size_t>(total));
    Check(MPI_Allgatherv(bytes.data(), mine, MPI_BYTE, all.data(), counts.data(), offsets.data(),
                         MPI_BYTE, MPI_COMM_WORLD),
          "all-gather");
    std::vector<std::vector<uint8_t>> out(static_cast<size_t>(size_));
    for (int r = 0; r < size_; ++r) {
      const auto* p = all.data() + offsets[size_t(r)];
      out[size_t(r)].assign(p, p + counts[size_t(r)]);
    }
    return out;
  }

  void OrderedSum(const Buffers& sums, const std::function<void(bool)>& add_own) override {
    // A chain in rank order (receive, add, send on), then the last rank's totals to all: the
    // sums are added in the one-process order, which a tree all-reduce would not keep.
    constexpr int kTag = 17;
    if (rank_ > 0) {
      for (const auto& [p, n] : sums) {
        InPieces(n, [&](int64_t at, int count) {
          Check(MPI_Recv(p + at, count, MPI_FLOAT, rank_ - 1, kTag, MPI_COMM_WORLD,
                         MPI_STATUS_IGNORE),
                "ordered sum (receive)");
        });
      }
    }
    add_own(rank_ > 0);
    if (rank_ + 1 < size_) {
      for (const auto& [p, n] : sums) {
        InPieces(n, [&](int64_t at, int count) {
          Check(MPI_Send(p + at, count, MPI_FLOAT, rank_ + 1, kTag, MPI_COMM_WORLD),
                "ordered sum (send)");
        });
      }
    }
    for (const auto& [p, n] : sums) {
      InPieces(n, [&](int64_t at, int count) {
        Check(MPI_Bcast(p + at, count, MPI_FLOAT, size_ - 1, MPI_COMM_WORLD),
              "ordered sum (broadcast)");
      });
    }
  }

 private:
  int rank_ = 0, size_ = 1;
};

bool LaunchedByMpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace

std::unique_ptr<MpiWorld> MpiWorld::FromEnvironment() {
  if (!LaunchedByMpi()) return nullptr;
  return std::unique_ptr<MpiWorld>(new MpiWorld());
}

MpiWorld::MpiWorld() {
  int provided = 0;
  // Collectives come from one thread at a time (the learner loop's), not always the main one.
  Check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided), "init");
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Finalize();
    throw std::runtime_error("MPI: this MPI library does not offer MPI_THREAD_SERIALIZED");
  }
  // Errors are returned (and thrown as std::runtime_error) instead of ending the process.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  parallel_ = std::make_unique<MpiDataParallel>();
}

MpiWorld::~MpiWorld() {
  parallel_.reset();
  MPI_Finalize();
}

int MpiWorld::rank() const { return parallel_->rank(); }
int MpiWorld::size() const { return parallel_->size(); }
DataParallel& MpiWorld::parallel() { return *parallel_; }

int FollowRankZero(MpiWorld& world, const char* command) {
  // mpirun hands SIGINT / SIGTERM to every rank: rank 0 then ends the run as at a budget
  // (checkpoint, final weights) and releases the others, which must live until it does.
  std::signal(SIGINT, SIG_IGN);
  std::signal(SIGTERM, SIG_IGN);
  try {
    const SharedRun run = ShareRun(world.parallel(), {});
    if (run.threads > 0) nn::SetNumThreads(run.threads);
    LearnerRunSettings settings;
    settings.config = run.config;
    settings.parallel = &world.parallel();
    settings.rank_workers = run.rank_workers;
    const int64_t updates = RunLearnerFollower(settings);
    fmt::print("{} rank {} of {}: trained {} updates with rank 0\n", command, world.rank(),
               world.size(), updates);
    return 0;
  } catch (const std::exception& e) {
    fmt::print(stderr, "{} (rank {} of {}): {}\n", command, world.rank(), world.size(), e.what());
    std::fflush(stderr);
    world.Abort(1);
  }
}

void MpiWorld::Abort(int code) {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

std::optional<int> JoinMpiRanks(std::unique_ptr<MpiWorld>& world, const char* command) {
  try {
    world = MpiWorld::FromEnvironment();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", command, e.what());
    return 1;
  }
  if (world && world->size() > 1 && world->rank() > 0) return FollowRankZero(*world, command);
  return std::nullopt;
}

}  // namespace srmt::learner
