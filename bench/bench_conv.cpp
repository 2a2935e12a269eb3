// The encoder's 3x3 convolution by im2col and by Winograd F(2x2,3x3) (common/nn/conv.hpp), at
// the lifelong model's shape (11x11 maps, 64 filters, the model's chunk of 256 rows) and the
// Bottleneck's (5x5, 8 filters), forward and backward, fp32, one thread. Prints each time and
// the im2col / Winograd ratio measured in the same run.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "common/nn/conv.hpp"
#include "common/nn/tensor.hpp"

namespace srmt::nn {
namespace {

struct Shape {
  int64_t B, H, C, OC;
};
// The lifelong encoder's residual and first convolutions, then the Bottleneck's.
const Shape kShapes[] = {{256, 11, 64, 64}, {256, 11, 3, 64}, {1024, 5, 8, 8}, {1024, 5, 3, 8}};
constexpr int kNumShapes = 4;

struct Data {
  std::vector<float> x, w, b, out, dout, dx, dw, db;
  explicit Data(const Shape& s) {
    std::mt19937_64 rng(1);
    std::normal_distribution<float> nd(0.f, 1.f);
    auto fill = [&](std::vector<float>& v, int64_t n, float scale) {
      v.resize(n);
      for (float& e : v) e = nd(rng) * scale;
    };
    const int64_t px = s.B * s.H * s.H;
    fill(x, px * s.C, 1.f);
    fill(w, s.OC * s.C * 9, 0.05f);
    fill(b, s.OC, 0.1f);
    fill(dout, px * s.OC, 1.f);
    out.resize(px * s.OC);
    dx.assign(px * s.C, 0.f);
    dw.assign(s.OC * s.C * 9, 0.f);
    db.assign(s.OC, 0.f);
  }
};

void Run(benchmark::State& state, bool backward) {
  const Shape& s = kShapes[state.range(0)];
  const ConvAlgo algo = state.range(1) ? ConvAlgo::kWinograd : ConvAlgo::kIm2col;
  const Compute compute = state.range(1) == 2 ? Compute::kBf16 : Compute::kFp32;
  Data d(s);
  for (auto _ : state) {
    if (backward)
      conv3x3_backward(d.dx.data(), d.dw.data(), d.db.data(), d.dout.data(), d.x.data(), d.w.data(),
                       s.B, s.H, s.H, s.C, s.OC, algo, compute);
    else
      conv3x3_forward(d.out.data(), d.x.data(), d.w.data(), d.b.data(), s.B, s.H, s.H, s.C, s.OC,
                      algo, compute);
    benchmark::ClobberMemory();
  }
  // Multiply-adds of the direct convolution (backward: dinp and dweight, twice forward's).
  const double macs = double(s.B) * s.H * s.H * s.C * s.OC * 9 * (backward ? 2 : 1);
  state.counters["direct_GFLOP/s"] =
      benchmark::Counter(2 * macs * double(state.iterations()) / 1e9, benchmark::Counter::kIsRate);
  state.SetLabel(std::to_string(s.H) + "x" + std::to_string(s.H) + " C" + std::to_string(s.C) +
                 " OC" + std::to_string(s.OC) + " B" + std::to_string(s.B) +
                 (state.range(1) == 2 ? " winograd bf16"
                  : state.range(1)    ? " winograd"
                                      : " im2col"));
}

void BM_Forward(benchmark::State& st) { Run(st, false); }
void BM_Backward(benchmark::State& st) { Run(st, true); }
BENCHMARK(BM_Forward)->ArgsProduct({{0, 1, 2, 3}, {0, 1, 2}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Backward)->ArgsProduct({{0, 1, 2, 3}, {0, 1, 2}})->Unit(benchmark::kMillisecond);

// Collects the median times and prints im2col / Winograd per shape and pass.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median") continue;
      times_[r.benchmark_name()] = r.GetAdjustedRealTime();
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    for (const char* pass : {"BM_Forward", "BM_Backward"})
      for (int sh = 0; sh < kNumShapes; ++sh) {
        const std::string base = std::string(pass) + "/" + std::to_string(sh) + "/";
        auto find = [&](int a) {
          for (const auto& [name, t] : times_)
            if (name.rfind(base + std::to_string(a), 0) == 0) return t;
          return 0.0;
        };
        const double im2col = find(0), wino = find(1), bf16 = find(2);
        if (im2col > 0 && wino > 0 && bf16 > 0)
          std::printf(
              "%-9s %2lldx%-2lld C%-3lld OC%-3lld im2col / winograd: %.2fx, im2col / "
              "winograd bf16: %.2fx\n",
              pass + 3, (long long)kShapes[sh].H, (long long)kShapes[sh].H,
              (long long)kShapes[sh].C, (long long)kShapes[sh].OC, im2col / wino, im2col / bf16);
      }
  }

 private:
  std::map<std::string, double> times_;
};

}  // namespace
}  // namespace srmt::nn

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  srmt::nn::SetNumThreads(1);  // one thread, as the model's row workers run it
  srmt::nn::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
}
