// bench_data_parallel (under mpirun): what data-parallel training costs in communication for
// one experiment config's model, per rank: the ordered gradient sum of every minibatch (the
// model's trainable parameters as floats along the rank chain, then broadcast: what
// PpoLearner does) and the broadcast of one update's experience (its chunks, as rank 0 sends
// them). Prints wall and CPU seconds per call of this rank (median of --repeat) and the bytes;
// bench/data_parallel.sh turns them, with srmt_model bench's training samples per CPU second,
// into when data-parallel training pays.
#include <fmt/format.h>
#include <time.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <vector>

#include "common/config/loader.hpp"
#include "common/config/resolve.hpp"
#include "common/model/model.hpp"
#include "learner/mpi/mpi_world.hpp"

namespace {

double CpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

struct Cost {
  double wall = 0.0, cpu = 0.0;
};

template <typename F>
Cost Median(int repeat, F&& f) {
  std::vector<double> wall, cpu;
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = CpuSeconds();
    f();
    cpu.push_back(CpuSeconds() - c0);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"data-parallel communication cost per rank (run under mpirun)"};
  std::string config_path;
  int repeat = 5;
  bool experience = true;
  app.add_option("--config", config_path, "experiment config (its model and batch)")->required();
  app.add_option("--repeat", repeat, "calls timed; the median is printed")
      ->check(CLI::Range(1, 1000));
  app.add_flag("!--no-experience", experience, "skip the experience broadcast");
  CLI11_PARSE(app, argc, argv);
  auto world = srmt::learner::MpiWorld::FromEnvironment();
  if (!world) {
    fmt::print(stderr, "bench_data_parallel: start it with mpirun\n");
    return 2;
  }
  try {
    const srmt::config::Config cfg = srmt::config::LoadConfigFile(config_path);
    const srmt::model::ModelConfig model = srmt::config::ModelConfigFrom(cfg);
    // Every parameter (the learner sums the trainable prefix: core.wpe's unused rows aside).
    const int64_t params = srmt::model::LayoutOf(model).total();
    srmt::learner::DataParallel& dp = world->parallel();
    const auto n = static_cast<size_t>(params);
    std::vector<float> sums(n), own(n, 1.0f);
    const srmt::learner::DataParallel::Buffers buffers{{sums.data(), params}};
    dp.OrderedSum(buffers, [&](bool) {});  // connections up
    const Cost sum = Median(repeat, [&] {
      dp.OrderedSum(buffers, [&](bool prefixed) {
        for (int64_t i = 0; i < params; ++i)
          sums[size_t(i)] = (prefixed ? sums[size_t(i)] : 0.f) + own[size_t(i)];
      });
    });
    const srmt::rollout::ChunkShape shape = srmt::config::ChunkShapeFrom(cfg, model);
    // One minibatch's worth of chunks, sent as rank 0 sends an update's experience (in
    // messages of about 64 MB); an update's is num_batches_per_epoch times as many bytes.
    const int64_t per_chunk = srmt::rollout::ChunkBytes(shape);
    const int64_t chunks = std::max<int64_t>(1, cfg.sampling.batch_size / shape.num_samples());
    const int64_t per_message = std::max<int64_t>(1, (int64_t(64) << 20) / per_chunk);
    const int64_t bytes = chunks * per_chunk;
    Cost cast;
    if (experience) {
      std::vector<uint8_t> message;
      cast = Median(std::max(1, repeat / 2), [&] {
        for (int64_t sent = 0; sent < chunks; sent += per_message) {
          const int64_t in_message = std::min(per_message, chunks - sent);
          message.assign(dp.rank() == 0 ? size_t(in_message * per_chunk) : 0, 7);
          dp.Broadcast(message);
        }
      });
    }
    const int64_t samples = cfg.sampling.batch_size * cfg.sampling.num_batches_per_epoch;
    fmt::print(
        "{{\"rank\": {}, \"ranks\": {}, \"params\": {}, \"gradient_bytes\": {}, "
        "\"sum_wall_s\": {:.4f}, \"sum_cpu_s\": {:.4f}, \"minibatch_samples\": {}, "
        "\"experience_samples\": {}, \"minibatch_experience_bytes\": {}, "
        "\"minibatch_experience_wall_s\": {:.4f}, \"minibatch_experience_cpu_s\": {:.4f}}}\n",
        dp.rank(), dp.size(), params, params * 4, sum.wall, sum.cpu, cfg.sampling.batch_size,
        samples, experience ? bytes : 0, cast.wall, cast.cpu);
  } catch (const std::exception& e) {
    fmt::print(stderr, "bench_data_parallel: {}\n", e.what());
    world->Abort(1);
  }
  return 0;
}
