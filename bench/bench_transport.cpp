// Transport latency and throughput on one host against a plain memcpy of the same bytes:
// a ~16 MB weights broadcast to N reader processes (publish to checksum-verified copy in
// every reader) and trajectory chunks (one at a time for latency, back to back for
// throughput). Reader processes are this executable re-run with `reader`. `--preset lifelong`
// sizes the weights as that model's parameters.
#include <fcntl.h>
#include <fmt/format.h>
#include <malloc.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/checkpoint/crc32c.hpp"
#include "common/model/model.hpp"
#include "common/rollout/synthetic_payloads.hpp"
#include "common/transport/participant.hpp"
#include "common/transport/trajectory_channel.hpp"
#include "common/transport/weights_channel.hpp"
#include "common/util/cli_checks.hpp"

extern char** environ;

namespace {

namespace tr = srmt::transport;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Median milliseconds of `f` over `reps` runs.
template <class F>
double TimeMs(int reps, F f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto start = Clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  return Median(t);
}

long MinorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

double MemcpyMs(size_t bytes) {
  std::vector<char> src(bytes, 1), dst(bytes, 0);
  return TimeMs(9, [&] {
    std::memcpy(dst.data(), src.data(), bytes);
    asm volatile("" : : "r"(dst.data()) : "memory");
  });
}

struct Child {
  pid_t pid = -1;
  std::string log;
  int status = 0;  // waitpid's, once reaped
};

Child Spawn(const std::vector<std::string>& argv, const std::string& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> copy = argv;
  std::vector<char*> args;
  for (auto& a : copy) args.push_back(a.data());
  args.push_back(nullptr);
  Child c;
  c.log = log;
  if (posix_spawn(&c.pid, args[0], &actions, nullptr, args.data(), environ) != 0) {
    throw std::runtime_error("posix_spawn failed");
  }
  posix_spawn_file_actions_destroy(&actions);
  return c;
}

// Waits at most `timeout` for the child, then kills it; returns its output.
std::string Reap(Child& c, milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  int status = 0;
  while (waitpid(c.pid, &status, WNOHANG) != c.pid) {
    if (Clock::now() >= end) {
      kill(c.pid, SIGKILL);
      waitpid(c.pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(milliseconds(5));
  }
  c.status = status;
  std::ifstream in(c.log);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every value of `key=` in `text`.
std::vector<double> Values(const std::string& text, const std::string& key) {
  std::vector<double> out;
  std::istringstream words(text);
  std::string w;
  while (words >> w) {
    if (w.rfind(key + "=", 0) == 0) out.push_back(std::stod(w.substr(key.size() + 1)));
  }
  return out;
}

struct Options {
  std::string profiles;
  int domain = 0;
  int64_t floats = 4 * 1024 * 1024;
  int rounds = 10;
  int warm_rounds = 3;
  std::vector<int> readers = {2, 8};
  srmt::rollout::ChunkShape shape{.rollout = 32,
                                  .num_agents = 64,
                                  .obs_channels = 2,
                                  .obs_size = 11,
                                  .hidden_size = 16,
                                  .history_len = 16,
                                  .num_actions = 5};
  int chunks = 200;
  int warm_chunks = 50;
  std::string self;
  std::string kind;  // reader mode: weights or trajectory
  int count = 0;     // reader mode: samples to receive
  int warm = 0;      // reader mode: trajectory samples before the timed span
};

tr::ParticipantConfig Config(const Options& o, const std::string& name) {
  tr::ParticipantConfig c;
  c.profiles_file = o.profiles;
  c.domain_id = o.domain;
  c.name = name;
  return c;
}

// Reader process: prints one lat_ms= per sample (publish -> verified copy in this process).
int RunReader(const Options& o) {
  tr::Participant participant(Config(o, "bench_reader"));
  if (o.kind == "weights") {
    tr::WeightsReader reader(participant);
    int64_t version = 0;
    for (int i = 0; i < o.count; ++i) {
      auto w = reader.WaitNewer(version, milliseconds(30000));
      if (w == nullptr || w->version <= version) return 2;
      const double ms = (NowNs() - w->publish_time_ns) * 1e-6;
      version = w->version;
      std::printf("lat_ms=%.3f version=%lld\n", ms, static_cast<long long>(version));
    }
  } else {
    tr::TrajectoryReader reader(participant);
    int64_t first_ns = 0;
    for (int i = 0; i < o.count; ++i) {
      auto c = reader.Take(milliseconds(30000));
      if (!c) return 2;
      const int64_t now = NowNs();
      if (i == o.warm) first_ns = c->publish_time_ns;
      std::printf("lat_ms=%.3f\n", (now - c->publish_time_ns) * 1e-6);
      if (i + 1 == o.count) std::printf("span_ms=%.3f\n", (now - first_ns) * 1e-6);
    }
  }
  std::fflush(stdout);
  return 0;
}

std::vector<std::string> ReaderArgv(const Options& o, const std::string& kind, int count,
                                    int warm = 0) {
  return {o.self,
          "--profiles",
          o.profiles,
          "--domain",
          std::to_string(o.domain),
          "reader",
          "--kind",
          kind,
          "--count",
          std::to_string(count),
          "--warm",
          std::to_string(warm)};
}

void BenchWeights(const Options& o, const std::filesystem::path& dir, int n) {
  tr::Participant participant(Config(o, "bench_weights_writer"));
  tr::WeightsWriter writer(participant);
  std::vector<Child> readers;
  for (int i = 0; i < n; ++i) {
    readers.push_back(Spawn(ReaderArgv(o, "weights", o.rounds),
                            (dir / fmt::format("weights_{}_{}.log", n, i)).string()));
  }
  if (!writer.WaitForReaders(n, milliseconds(30000))) {
    throw std::runtime_error(
        fmt::format("only {} of {} readers matched", writer.matched_readers(), n));
  }
  std::this_thread::sleep_for(milliseconds(500));  // let every reader finish discovery
  std::vector<tr::WeightsMessage> samples;
  std::vector<double> acked_ms;
  for (int r = 1; r <= o.rounds; ++r) {
    auto w = srmt::rollout::SyntheticWeights("bench", r, o.floats);
    const auto start = Clock::now();
    writer.Publish(w);
    writer.WaitForAcknowledgments(milliseconds(30000));
    acked_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    std::this_thread::sleep_for(milliseconds(100));
  }
  std::vector<std::vector<double>> lat(n);
  for (int i = 0; i < n; ++i) lat[i] = Values(Reap(readers[i], milliseconds(30000)), "lat_ms");
  std::vector<double> broadcast;  // per round: the slowest reader
  for (int r = 0; r < o.rounds; ++r) {
    double worst = 0.0;
    for (int i = 0; i < n; ++i) {
      if (r < static_cast<int>(lat[i].size())) worst = std::max(worst, lat[i][r]);
    }
    broadcast.push_back(worst);
  }
  // Drop the first rounds: allocations and page faults in fresh processes, and on the
  // zero-copy path the first pass through the writer's pool (13 blocks, 5 a version of the
  // lifelong model: 3 versions).
  broadcast.erase(
      broadcast.begin(),
      broadcast.begin() + std::min<ptrdiff_t>(o.warm_rounds, std::ssize(broadcast) - 1));
  const size_t bytes = static_cast<size_t>(o.floats) * sizeof(float);
  const double memcpy_ms = MemcpyMs(bytes);
  const double bcast = Median(broadcast);
  std::string each;
  for (double b : broadcast) each += fmt::format(" {:.1f}", b);
  std::printf("weights to %d readers, each round after the first %d (ms):%s\n", n, o.warm_rounds,
              each.c_str());
  std::printf("weights path: %s\n", writer.zero_copy() ? "zero-copy" : "CDR");
  std::printf(
      "weights %6.2f MB to %d readers: publish->all verified median %7.2f ms "
      "(min %7.2f), publish->all acked %7.2f ms | memcpy %5.2f ms, x%d memcpy %6.2f ms | "
      "ratio %5.1fx one memcpy, %4.1fx %d memcpys\n",
      bytes / 1e6, n, bcast, *std::min_element(broadcast.begin(), broadcast.end()),
      Median(acked_ms), memcpy_ms, n, n * memcpy_ms, bcast / memcpy_ms, bcast / (n * memcpy_ms), n);
}

void BenchTrajectories(const Options& o, const std::filesystem::path& dir) {
  const auto probe = srmt::rollout::SyntheticChunk("bench", 0, 0, 0, o.shape);
  const size_t bytes = static_cast<size_t>(probe.payload_bytes());
  const double memcpy_ms = MemcpyMs(bytes);
  tr::TrajectoryWriterOptions options;
  // Latency: one chunk at a time, each acknowledged before the next.
  {
    // The first 30 are not timed: a fresh writer's first pass through its pool page-faults
    // (the zero-copy path's pool is 26 blocks), as in the throughput run below.
    const int n = 50, warm = 30;
    tr::Participant participant(Config(o, "bench_traj_writer"));
    tr::TrajectoryWriter writer(participant, options);
    Child reader =
        Spawn(ReaderArgv(o, "trajectory", warm + n), (dir / "traj_latency.log").string());
    if (!writer.WaitForReaders(1, milliseconds(30000))) throw std::runtime_error("no reader");
    std::this_thread::sleep_for(milliseconds(300));
    for (int s = 0; s < warm + n; ++s) {
      writer.Push(srmt::rollout::SyntheticChunk("bench", 1, 0, s, o.shape));
      writer.WaitForAcknowledgments(milliseconds(10000));
      std::this_thread::sleep_for(milliseconds(10));
    }
    auto lat = Values(Reap(reader, milliseconds(30000)), "lat_ms");
    lat.erase(lat.begin(), lat.begin() + std::min<ptrdiff_t>(warm, std::ssize(lat)));
    std::printf("trajectory path: %s\n", writer.zero_copy() ? "zero-copy" : "CDR");
    std::printf(
        "trajectory chunk %5.2f MB: latency median %6.2f ms (min %6.2f) | memcpy %5.3f ms "
        "| ratio %5.1fx\n",
        bytes / 1e6, Median(lat), lat.empty() ? 0.0 : *std::min_element(lat.begin(), lat.end()),
        memcpy_ms, Median(lat) / memcpy_ms);
  }
  // Throughput: `chunks` back to back (synthetic chunks made beforehand), after `warm` chunks
  // that are not timed: a fresh writer's first pass through its memory page-faults (with the
  // zero-copy path, its shared-memory pool; in steady state a pool is reused, not faulted).
  {
    tr::Participant participant(Config(o, "bench_traj_writer"));
    tr::TrajectoryWriter writer(participant, options);
    const int warm = o.warm_chunks;
    std::vector<tr::TrajectoryMessage> chunks;
    for (int s = 0; s < warm + o.chunks; ++s)
      chunks.push_back(srmt::rollout::SyntheticChunk("bench", 2, 0, s, o.shape));
    Child reader =
        Spawn(ReaderArgv(o, "trajectory", warm + o.chunks, warm), (dir / "traj_tput.log").string());
    if (!writer.WaitForReaders(1, milliseconds(30000))) throw std::runtime_error("no reader");
    std::this_thread::sleep_for(milliseconds(300));
    for (int s = 0; s < warm; ++s) writer.Push(std::move(chunks[s]));
    writer.WaitForAcknowledgments(milliseconds(30000));
    std::this_thread::sleep_for(milliseconds(100));
    const long faults_before = MinorFaults();
    const auto start = Clock::now();
    for (int s = warm; s < warm + o.chunks; ++s) writer.Push(std::move(chunks[s]));
    const long push_faults = MinorFaults() - faults_before;
    const double push_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    writer.WaitForAcknowledgments(milliseconds(30000));
    const double wall_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    const auto out = Reap(reader, milliseconds(30000));
    const auto span = Values(out, "span_ms");
    const double ms = span.empty() ? wall_ms : span.back();
    const double mb_s = o.chunks * bytes / 1e6 / (ms * 1e-3);
    const double memcpy_mb_s = bytes / 1e6 / (memcpy_ms * 1e-3);
    std::printf(
        "trajectory throughput: %d chunks in %7.1f ms = %7.1f chunks/s, %7.1f MB/s | "
        "memcpy %7.1f MB/s | ratio %5.1fx (writer's pushes %.1f ms; dropped %lld, full-history "
        "retries %lld; %ld page faults)\n",
        o.chunks, ms, o.chunks / (ms * 1e-3), mb_s, memcpy_mb_s, memcpy_mb_s / mb_s, push_ms,
        static_cast<long long>(writer.stats().dropped),
        static_cast<long long>(writer.stats().retries), push_faults);
  }
}

// The profiles file `from` without its *_zero_copy data_writer / data_reader profiles.
std::string WithoutZeroCopy(const std::string& from) {
  std::ifstream in(from);
  std::stringstream text;
  text << in.rdbuf();
  static const std::regex profile(
      R"(<(data_writer|data_reader) profile_name="[A-Za-z0-9_]*_zero_copy">[\s\S]*?</\1>)");
  return std::regex_replace(text.str(), profile, "");
}

// This benchmark twice, as children with the same arguments: the CDR path (a copy of the
// profiles file less its zero-copy profiles), then the zero-copy path (the file as given).
int SideBySide(const Options& o, int argc, char** argv) {
  const auto dir =
      std::filesystem::temp_directory_path() / fmt::format("srmt_bench_transport_{}", getpid());
  std::filesystem::create_directories(dir);
  const auto cdr_file = (dir / "profiles_cdr.xml").string();
  std::ofstream(cdr_file) << WithoutZeroCopy(o.profiles);
  int rc = 0;
  for (const auto& [label, file] :
       {std::pair<std::string, std::string>{"CDR (today's path)", cdr_file},
        {"zero-copy (data-sharing, loans)", o.profiles}}) {
    std::vector<std::string> args = {o.self};
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--side-by-side") continue;
      if (a == "--profile" || a == "--profiles") {
        ++i;
        continue;
      }
      if (a.rfind("--profile=", 0) == 0 || a.rfind("--profiles=", 0) == 0) continue;
      args.push_back(a);
    }
    args.push_back("--profile");
    args.push_back(file);
    std::printf("== %s: %s\n", label.c_str(), file.c_str());
    std::fflush(stdout);
    Child c = Spawn(args, (dir / "side.log").string());
    const std::string out = Reap(c, milliseconds(600000));
    std::fputs(out.c_str(), stdout);
    std::fflush(stdout);
    if (!WIFEXITED(c.status) || WEXITSTATUS(c.status) != 0) rc = 1;
  }
  std::filesystem::remove_all(dir);
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  // As actor and learner do (srmt::nn::TuneAllocator): large blocks stay in the heap, so a
  // received sample's arrays do not page-fault fresh mmap()s (4.5 MB: 11 ms vs 2 ms here).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  Options o;
  CLI::App app{"SRMT transport benchmark (one host)"};
  srmt::util::StandardCommandLine(app);
  app.add_option("--profile,--profiles", o.profiles,
                 "Fast DDS XML profiles (deploy/profiles/local.xml: CDR; "
                 "local-zero-copy.xml: zero-copy, and both with --side-by-side)")
      ->required();
  app.add_option("--domain", o.domain, "DDS domain id (default: from the pid)");
  app.add_option("--floats", o.floats, "weights size in float32");
  std::string preset;
  app.add_option("--preset", preset,
                 "weights of this model preset (bottleneck, lifelong) instead of --floats");
  app.add_option("--rounds", o.rounds, "weights publications per reader count");
  app.add_option("--warm-rounds", o.warm_rounds,
                 "first publications not counted (fresh memory and pool page-faults)");
  app.add_option("--readers", o.readers, "reader process counts");
  app.add_option("--chunks", o.chunks, "chunks for the throughput run");
  app.add_option("--warm-chunks", o.warm_chunks,
                 "untimed chunks before the throughput run (a fresh writer's page faults)");
  bool side_by_side = false;
  app.add_flag("--side-by-side", side_by_side,
               "run twice, first with the profiles file less its *_zero_copy profiles (the CDR "
               "path), then as given (the zero-copy path where it defines them)");
  CLI::App* reader = app.add_subcommand("reader", "(internal) a reader process");
  reader->add_option("--kind", o.kind)->required();
  reader->add_option("--count", o.count)->required();
  reader->add_option("--warm", o.warm);
  CLI11_PARSE(app, argc, argv);
  o.self = std::filesystem::canonical("/proc/self/exe").string();
  if (reader->parsed()) {
    try {
      return RunReader(o);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_transport reader: %s\n", e.what());
      return 1;
    }
  }
  if (side_by_side) return SideBySide(o, argc, argv);
  if (o.domain == 0) o.domain = 1 + static_cast<int>(getpid() % 230);
  if (!preset.empty()) {
    o.floats = static_cast<int64_t>(
        srmt::model::SrmtModel<float>(srmt::model::Preset(preset)).params().size());
    std::printf("weights: the %s preset's %lld parameters\n", preset.c_str(),
                static_cast<long long>(o.floats));
  }
  const auto dir =
      std::filesystem::temp_directory_path() / fmt::format("srmt_bench_transport_{}", getpid());
  std::filesystem::create_directories(dir);
  const size_t wbytes = static_cast<size_t>(o.floats) * sizeof(float);
  std::vector<float> params(static_cast<size_t>(o.floats), 1.0f);
  std::printf("components: CRC-32C of %.2f MB %.2f ms, memcpy %.2f ms\n", wbytes / 1e6,
              TimeMs(5, [&] { srmt::checkpoint::Crc32c(params.data(), wbytes); }),
              MemcpyMs(wbytes));
  try {
    for (int n : o.readers) BenchWeights(o, dir, n);
    BenchTrajectories(o, dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_transport: %s\n", e.what());
    std::filesystem::remove_all(dir);
    return 1;
  }
  std::filesystem::remove_all(dir);
  return 0;
}
