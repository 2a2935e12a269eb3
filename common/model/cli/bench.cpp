// srmt_model bench: inference agent-steps/s and training samples/s (forward+backward+Adam).
#include <fmt/format.h>
#include <time.h>

#include <chrono>
#include <random>

#include "common/model/cli/commands.hpp"
#include "common/model/model.hpp"
#include "common/nn/layers.hpp"
#include "common/nn/params.hpp"
#include "common/nn/tensor.hpp"
#include "common/util/check.hpp"

namespace srmt::model::cli {

namespace {

using Clock = std::chrono::steady_clock;

std::vector<float> Random(int64_t n, std::mt19937_64& rng, float scale) {
  std::normal_distribution<float> nd(0.f, scale);
  std::vector<float> v(n);
  for (float& x : v) x = nd(rng);
  return v;
}

double CpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

struct Rates {
  double wall = 0;  // calls per wall-clock second
  double cpu = 0;   // calls per CPU second of this process (robust on a busy machine)
};

// Runs fn at least 3 times and for at least `seconds`.
template <typename F>
Rates Rate(F&& fn, double seconds) {
  fn();  // warm-up (allocations, caches)
  int64_t calls = 0;
  const auto t0 = Clock::now();
  const double c0 = CpuSeconds();
  double el = 0;
  while (calls < 3 || el < seconds) {
    fn();
    ++calls;
    el = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  return {double(calls) / el, double(calls) / (CpuSeconds() - c0)};
}

// Single-precision GEMM rate of Eigen on this machine (GFLOP/s), the peak we compare with.
double MatmulPeak(double seconds) {
  const int64_t n = 1024;
  nn::MatRM<float> a = nn::MatRM<float>::Random(n, n), b = nn::MatRM<float>::Random(n, n), c(n, n);
  const double r = Rate([&] { c.noalias() = a * b; }, seconds).wall;
  return r * 2.0 * double(n * n * n) / 1e9;
}

}  // namespace

void RunBench(const BenchOptions& o) {
  nn::SetNumThreads(o.threads);
  ModelConfig cfg = Preset(o.preset, ParseCore(o.core));
  cfg.compute = ParseCompute(o.compute);
  const bool big = o.preset == "lifelong";
  const int64_t rows = o.rows > 0 ? o.rows : (big ? 1024 : 512);
  const int64_t mb = o.minibatch > 0 ? o.minibatch : (big ? 1024 : 4096);
  const int64_t agents = o.agents_per_env > 0 ? o.agents_per_env : (big ? 64 : 2);
  const int64_t H = cfg.hidden_size, L = cfg.history_len, A = cfg.num_actions;
  const int64_t obs_n = int64_t(cfg.obs_channels) * cfg.obs_size * cfg.obs_size;
  SrmtModel<float> model(cfg);
  model.InitWeights(1);
  std::mt19937_64 rng(2);

  // Inference: the agents of rows/agents environments, shared memory grouped per environment.
  const int64_t envs = (rows + agents - 1) / agents;
  std::vector<float> obs = Random(rows * obs_n, rng, 1.f), mem = Random(rows * H, rng, 1.f),
                     hist = Random(rows * L * H, rng, 1.f),
                     shared = Random(envs * agents * H, rng, 1.f);
  std::vector<uint8_t> first(rows, 0);
  std::vector<int32_t> env_of(rows);
  for (int64_t r = 0; r < rows; ++r) env_of[r] = int32_t(r / agents);
  StepBatch<float> ib{rows,          obs.data(), mem.data(), hist.data(),  first.data(),
                      shared.data(), envs,       agents,     env_of.data()};
  std::vector<float> logits(rows * A), value(rows), newmem(rows * H), enc(rows * H);
  const Rates infer_calls =
      !o.infer ? Rates{}
               : Rate(
                     [&] {
                       model.Infer(ib, {logits.data(), value.data(), newmem.data(), enc.data()});
                     },
                     o.seconds);
  const double infer_rate = infer_calls.wall * double(rows);

  // Training: every stored step carries its own shared memory (no sharing assumed).
  std::vector<float> tobs = Random(mb * obs_n, rng, 1.f), tmem = Random(mb * H, rng, 1.f),
                     thist = Random(mb * L * H, rng, 1.f),
                     tshared = Random(mb * agents * H, rng, 1.f), adv = Random(mb, rng, 1.f),
                     ret = Random(mb, rng, 1.f);
  std::vector<uint8_t> tfirst(mb, 0);
  std::vector<int32_t> actions(mb);
  for (int64_t r = 0; r < mb; ++r) actions[r] = int32_t(rng() % A);
  StepBatch<float> tb{mb, tobs.data(), tmem.data(), thist.data(), tfirst.data(), tshared.data(),
                      mb, agents,      nullptr};
  nn::Adam<float> adam(model.layout().total());
  nn::AdamConfig acfg;
  acfg.lr = 1e-4;
  // Called concurrently by the model's workers: scratch is per call.
  auto loss = [&](int64_t r0, int64_t n, const float* lg, const float* v, float* dlg, float* dv) {
    std::vector<float> lp, ent, dlp, dent;
    lp.resize(n);
    ent.resize(n);
    dlp.resize(n);
    dent.resize(n);
    nn::categorical_forward(lp.data(), ent.data(), lg, actions.data() + r0, n, A);
    for (int64_t i = 0; i < n; ++i) {
      dlp[i] = -adv[r0 + i] / float(mb);
      dent[i] = -0.0156f / float(mb);
      dv[i] = 0.5f * (v[i] - ret[r0 + i]) / float(mb);
    }
    nn::categorical_backward(dlg, dlp.data(), dent.data(), lg, actions.data() + r0, n, A);
  };
  std::mt19937_64 drop_rng(3);
  const Rates train_calls =
      !o.train ? Rates{}
               : Rate(
                     [&] {
                       model.ZeroGrads();
                       model.TrainStep(tb, loss, true, &drop_rng);
                       nn::clip_grad_norm(model.grads().data(), model.trainable_prefix(), 4.0);
                       adam.Step(model.params().data(), model.grads().data(),
                                 model.trainable_prefix(), acfg);
                     },
                     o.seconds);
  const double train_rate = train_calls.wall * double(mb);

  const double peak = MatmulPeak(std::min(1.0, o.seconds));
  const double infer_gflops = infer_rate * 2 * model.InferMacsPerRow(agents, double(agents)) / 1e9;
  // Backward costs about twice the forward; no sharing of keys/values in training.
  const double train_gflops = train_rate * 6 * model.InferMacsPerRow(agents, 1.0) / 1e9;
  if (o.json) {
    fmt::print(
        "{{\"preset\": \"{}\", \"core\": \"{}\", \"compute\": \"{}\", \"threads\": {}, \"rows\": "
        "{}, \"minibatch\": {}, "
        "\"agents_per_env\": {}, \"infer_agent_steps_per_s\": {:.1f}, \"train_samples_per_s\": "
        "{:.1f}, \"infer_agent_steps_per_cpu_s\": {:.1f}, \"train_samples_per_cpu_s\": {:.1f}, "
        "\"infer_gflops\": {:.2f}, \"train_gflops\": {:.2f}, \"matmul_peak_gflops\": {:.2f}}}\n",
        o.preset, o.core, o.compute, o.threads, rows, mb, agents, infer_rate, train_rate,
        infer_calls.cpu * double(rows), train_calls.cpu * double(mb), infer_gflops, train_gflops,
        peak);
  } else {
    fmt::print("preset {} core {} compute {} threads {}\n", o.preset, o.core, o.compute, o.threads);
    if (o.infer) {
      fmt::print("  inference ({} rows, {} agents/env): {:.0f} agent-steps/s, {:.1f} GFLOP/s\n",
                 rows, agents, infer_rate, infer_gflops);
    }
    if (o.train) {
      fmt::print("  training  (minibatch {}):           {:.0f} samples/s, {:.1f} GFLOP/s\n", mb,
                 train_rate, train_gflops);
    }
    fmt::print("  Eigen SGEMM 1024^3 peak:            {:.1f} GFLOP/s\n", peak);
  }
}

}  // namespace srmt::model::cli
