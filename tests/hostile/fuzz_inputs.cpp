// srmt_fuzz: a seeded mutation fuzzer for every file format and message the project reads:
// safetensors, scenario JSON, experiment config YAML, benchmark YAML (and its maps YAML),
// MovingAI maps, and the trajectory chunk message (its CDR bytes as Fast DDS hands them over).
// Each round mutates a valid seed input (bit flips, interesting bytes and numbers, deletions,
// duplications, splices, truncation) and feeds it to the project's own reader: it must either
// accept it or throw a std::exception, never crash, hang or leak (run it under the asan preset
// for the leak and UB checks). Usage: srmt_fuzz FORMAT --seconds S [--seed N] SEED_FILE...
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/config/loader.hpp"
#include "common/rollout/chunk_message.hpp"
#include "common/safetensors/safetensors.hpp"
#include "common/model/checkpoint.hpp"
#include "common/model/config.hpp"
#include "common/transport/idl_conversions.hpp"
#include "common/util/json_input.hpp"
#include "env_server/cli/scenario.hpp"
#include "env_server/env/environment.hpp"
#include "env_server/map/benchmark_set.hpp"
#include "env_server/map/map_registry.hpp"
#include "env_server/map/movingai.hpp"
#include "learner/dds/chunk_validation.hpp"

namespace {

using Bytes = std::string;

Bytes ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read seed " + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// One mutation of `in`, using `pool` (every seed) for splices.
Bytes Mutate(const Bytes& in, const std::vector<Bytes>& pool, std::mt19937_64& rng) {
  Bytes b = in;
  auto pick = [&](size_t n) { return n == 0 ? size_t(0) : size_t(rng() % n); };
  static const char* kTokens[] = {"-1", "0",   "4294967296", "3000000000", "1e309", "nan",
                                  "[",  "{",   "]",          "}",          "\"",    ":",
                                  ",",  "\\u", "null",       "true",       "- ",    "\n",
                                  "#",  "&a",  "*a",         "!!binary",   "...",   "@"};
  const int edits = 1 + int(rng() % 4);
  for (int e = 0; e < edits; ++e) {
    switch (rng() % 9) {
      case 0:  // flip a bit
        if (!b.empty()) b[pick(b.size())] ^= char(1 << (rng() % 8));
        break;
      case 1:  // an interesting byte
        if (!b.empty()) {
          static const unsigned char kBytes[] = {0x00, 0xff, 0x7f, 0x80, '\n', ' ', '9', '.'};
          b[pick(b.size())] = char(kBytes[rng() % sizeof(kBytes)]);
        }
        break;
      case 2:  // delete a range
        if (!b.empty()) {
          const size_t at = pick(b.size());
          b.erase(at, 1 + pick(std::min<size_t>(64, b.size() - at)));
        }
        break;
      case 3: {  // duplicate a range
        if (b.empty()) break;
        const size_t at = pick(b.size()), n = 1 + pick(std::min<size_t>(256, b.size() - at));
        b.insert(pick(b.size() + 1), b.substr(at, n));
        break;
      }
      case 4:  // insert a token
        b.insert(pick(b.size() + 1), kTokens[rng() % std::size(kTokens)]);
        break;
      case 5:  // truncate
        b.resize(pick(b.size() + 1));
        break;
      case 6: {  // splice another seed's range in
        const Bytes& o = pool[pick(pool.size())];
        if (o.empty()) break;
        const size_t at = pick(o.size()), n = 1 + pick(std::min<size_t>(256, o.size() - at));
        b.insert(pick(b.size() + 1), o.substr(at, n));
        break;
      }
      case 7: {  // overwrite 4 or 8 bytes with an extreme integer (lengths, counts, offsets)
        static const uint64_t kInts[] = {0,
                                         1,
                                         0x7fffffff,
                                         0x80000000,
                                         0xffffffff,
                                         uint64_t(1) << 40,
                                         ~uint64_t(0),
                                         0x7fffffffffffffff};
        const uint64_t v = kInts[rng() % std::size(kInts)];
        const size_t w = rng() % 2 ? 4 : 8;
        if (b.size() >= w) std::memcpy(b.data() + pick(b.size() - w + 1), &v, w);
        break;
      }
      default: {  // nest deeper
        const size_t at = pick(b.size() + 1);
        const size_t depth = 1 + pick(2000);
        b.insert(at, std::string(depth, rng() % 2 ? '[' : '{'));
        break;
      }
    }
  }
  return b;
}

// Every reader: accept or throw; whatever it accepts is used a little, as a user would.
void FeedSafetensors(const Bytes& b) {
  std::vector<std::byte> bytes(b.size());
  if (!b.empty()) std::memcpy(bytes.data(), b.data(), b.size());
  const srmt::safetensors::File f = srmt::safetensors::File::Parse(std::move(bytes), "fuzz");
  for (const auto& [name, t] : f.tensors()) {
    if (t.dtype == srmt::safetensors::Dtype::kF32) (void)t.ToVector<float>();
  }
  const auto it = f.metadata().find(srmt::model::kConfigKey);
  if (it != f.metadata().end()) {
    const srmt::model::ModelConfig c = srmt::model::ModelConfig::FromJson(it->second);
    srmt::model::SrmtModel<float> m(c);
    srmt::model::LoadParams(f, "fuzz", m);
  }
}

void FeedScenario(const Bytes& b) {
  const srmt::env::Scenario sc = srmt::env::ParseScenario(srmt::util::ParseJson(b, "fuzz"), "fuzz");
  srmt::env::Environment env(sc.grid, sc.config);
  srmt::env::EnvBuffers buffers(env.num_agents(), env.obs_radius());
  env.Reset(buffers.view());
  std::vector<int32_t> actions(size_t(env.num_agents()), 1);
  for (int t = 0; t < 3; ++t) env.Step(actions, buffers.view());
}

void FeedConfig(const Bytes& b) { (void)srmt::config::LoadConfigString(b, {}); }

void FeedBenchmark(const Bytes& b, const srmt::env::MapRegistry& maps) {
  (void)srmt::env::BenchmarkSet::Parse(b, "fuzz", maps);
}

void FeedMaps(const Bytes& b) {
  srmt::env::MapRegistry maps;
  maps.LoadString(b, "fuzz");
}

void FeedMovingAi(const Bytes& b) { (void)srmt::env::ParseMovingAiMap(b, "fuzz"); }

// The CDR bytes of a trajectory chunk, deserialised as Fast DDS does on receipt, then the
// learner's validation and, if sound, the conversion its learner reads.
void FeedChunk(const Bytes& b) {
  srmt::msg::TrajectoryPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(uint32_t(b.size() + 8));
  std::memcpy(payload.data, b.data(), b.size());
  payload.length = uint32_t(b.size());
  srmt::msg::Trajectory sample;
  if (!type.deserialize(&payload, &sample)) throw std::invalid_argument("CDR refused");
  srmt::transport::TrajectoryMessage m = srmt::transport::MoveFromIdl(sample);
  srmt::learner::ChunkExpectation x;
  x.experiment = "fuzz";
  x.shape = {8, 2, 3, 5, 16, 8, 5};
  const auto verdict = srmt::learner::ValidateChunk(m, x, 10);
  if (verdict.ok()) (void)srmt::rollout::FromMessage(std::move(m));
}

// A sound chunk's CDR bytes, the seed of the chunk format.
Bytes ChunkSeed() {
  const int T = 8, A = 2, H = 16, L = 8, N = 5, O = 3 * 5 * 5;
  srmt::transport::TrajectoryMessage m;
  m.experiment = "fuzz";
  m.worker_id = 1;
  m.env_id = 0;
  m.sequence_number = 3;
  m.weights_version = 2;
  m.rollout = T;
  m.num_agents = A;
  m.obs_shape = {3, 5, 5};
  m.hidden_size = H;
  m.history_len = L;
  m.shared_memory_size = A;
  m.num_actions = N;
  const size_t in = size_t((T + 1) * A), out = size_t(T * A);
  m.observations.assign(in * O, 0.0f);
  m.history.assign(in * L * H, 0.0f);
  m.shared_memory.assign(in * H, 0.0f);
  m.first_step.assign(in, 0);
  m.actions.assign(out, 1);
  m.log_probs.assign(out, -1.6f);
  m.logits.assign(out * N, 0.0f);
  m.values.assign(out, 0.5f);
  m.rewards.assign(out, 0.01f);
  m.dones.assign(out, 0);
  m.time_outs.assign(out, 0);
  m.valids.assign(out, 1);
  srmt::msg::Trajectory sample;
  srmt::transport::MoveToIdl(m, sample);
  srmt::msg::TrajectoryPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  if (!type.serialize(&sample, &payload)) throw std::runtime_error("cannot serialise the seed");
  return Bytes(reinterpret_cast<const char*>(payload.data), payload.length);
}

// A small model's checkpoint (every tensor and the config metadata), the safetensors seed.
Bytes SafetensorsSeed() {
  srmt::model::ModelConfig c = srmt::model::Preset("bottleneck");
  c.num_filters = 2;
  c.num_res_blocks = 1;
  c.hidden_size = 4;
  c.num_heads = 1;
  c.history_len = 2;
  c.max_position_embeddings = 8;
  srmt::model::SrmtModel<float> m(c);
  m.InitWeights(1);
  const auto path = std::filesystem::temp_directory_path() /
                    fmt::format("srmt_fuzz_seed_{}.safetensors", ::getpid());
  srmt::model::SaveCheckpoint(m, path.string());
  Bytes b = ReadAll(path.string());
  std::filesystem::remove(path);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"srmt_fuzz: seeded mutation fuzzing of the project's input readers"};
  std::string format;
  std::vector<std::string> seeds;
  double seconds = 5.0;
  uint64_t seed = 1;
  std::string maps_file;
  app.add_option("format", format,
                 "safetensors, scenario, config, benchmark, maps, movingai, chunk")
      ->required()
      ->check(CLI::IsMember(
          {"safetensors", "scenario", "config", "benchmark", "maps", "movingai", "chunk"}));
  app.add_option("seeds", seeds, "valid inputs to mutate (chunk: none, one is built)");
  app.add_option("--seconds", seconds, "how long to fuzz")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "the mutation generator's seed");
  app.add_option("--maps", maps_file, "benchmark: the maps YAML its map names resolve in");
  CLI11_PARSE(app, argc, argv);
  try {
    std::vector<Bytes> pool;
    for (const auto& s : seeds) pool.push_back(ReadAll(s));
    if (format == "chunk") pool.push_back(ChunkSeed());
    if (format == "safetensors") pool.push_back(SafetensorsSeed());
    if (pool.empty()) throw std::invalid_argument("give at least one seed file");
    srmt::env::MapRegistry maps;
    if (!maps_file.empty()) maps.LoadFile(maps_file);
    std::function<void(const Bytes&)> feed;
    if (format == "safetensors") feed = FeedSafetensors;
    if (format == "scenario") feed = FeedScenario;
    if (format == "config") feed = FeedConfig;
    if (format == "benchmark") feed = [&maps](const Bytes& b) { FeedBenchmark(b, maps); };
    if (format == "maps") feed = FeedMaps;
    if (format == "movingai") feed = FeedMovingAi;
    if (format == "chunk") feed = FeedChunk;
    // The seeds themselves must be accepted: otherwise the fuzzer mutates garbage.
    for (size_t i = 0; i < pool.size(); ++i) feed(pool[i]);
    std::mt19937_64 rng(seed);
    int64_t rounds = 0, accepted = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      const Bytes input = Mutate(pool[rng() % pool.size()], pool, rng);
      ++rounds;
      try {
        feed(input);
        ++accepted;
      } catch (const std::exception&) {
        // refused: what a bad input should get
      }
    }
    fmt::print("{}: {} inputs in {:.0f} s, {} accepted, {} refused, no crash\n", format, rounds,
               seconds, accepted, rounds - accepted);
  } catch (const std::exception& e) {
    fmt::print(stderr, "srmt_fuzz: {}\n", e.what());
    return 1;
  }
  return 0;
}
