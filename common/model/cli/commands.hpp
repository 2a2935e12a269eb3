// The srmt_model subcommands as library functions (main.cpp only parses flags).
#pragma once

#include <cstdint>
#include <string>

namespace srmt::model::cli {

struct InitOptions {
  std::string preset = "bottleneck";
  std::string core = "srmt";
  std::string config_json;  // optional JSON object overriding preset fields
  uint64_t seed = 0;
  std::string out;
};
void RunInit(const InitOptions& o);

struct ForwardOptions {
  std::string weights, inputs, out;
  std::string cotangents;  // vjp only
};
// forward: writes logits [B,A], value [B,1], new_memory [B,H], encoding [B,H].
void RunForward(const ForwardOptions& o);
// vjp: writes grad.<parameter> for every parameter and grad.memory/history/shared_memory.
void RunVjp(const ForwardOptions& o);

struct BenchOptions {
  std::string preset = "bottleneck";
  std::string core = "srmt";
  std::string compute = "fp32";  // the encoder's Winograd products: fp32 or bf16
  int64_t rows = 0;              // inference batch; 0: 512 (bottleneck) or 1024 (lifelong)
  int64_t minibatch = 0;         // training minibatch; 0: 4096 (bottleneck) or 1024 (lifelong)
  int64_t agents_per_env = 0;    // 0: 2 (bottleneck) or 64 (lifelong)
  int threads = 1;
  double seconds = 2.0;  // minimum measuring time per figure
  bool json = false;
  bool infer = true;  // measure inference
  bool train = true;  // measure training
};
void RunBench(const BenchOptions& o);

}  // namespace srmt::model::cli
