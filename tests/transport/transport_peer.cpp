// A DDS peer process for the transport integration tests: publishes or receives synthetic
// weights and trajectory chunks, checks every byte, prints key=value results, and exits
// within its bounds (every wait has a timeout).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "common/rollout/synthetic_payloads.hpp"
#include "common/transport/metrics_channel.hpp"
#include "common/transport/participant.hpp"
#include "common/transport/status_channel.hpp"
#include "common/transport/trajectory_channel.hpp"
#include "common/transport/weights_channel.hpp"
// The injector writes raw zero-copy blocks, past WeightsWriter's own checks.
#include "common/checkpoint/crc32c.hpp"
#include "common/transport/dds_entities.hpp"
#include "srmt_idl/weightsPubSubTypes.h"
// ... and raw zero-copy trajectory blocks.
#include "common/transport/chunk_encoding.hpp"
#include "srmt_idl/trajectoryPubSubTypes.h"

namespace {

namespace tr = srmt::transport;
using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

std::atomic<bool> g_stop{false};

void OnSignal(int) { g_stop.store(true); }

// Sleeps up to `ms`, waking early on a stop signal.
void SleepFor(int64_t ms) {
  const auto end = Clock::now() + milliseconds(ms);
  while (!g_stop.load() && Clock::now() < end) std::this_thread::sleep_for(milliseconds(5));
}

// Polls `pred` every 5 ms for at most `ms`.
template <class Pred>
bool WaitUntil(Pred pred, int64_t ms) {
  const auto end = Clock::now() + milliseconds(ms);
  while (!pred()) {
    if (g_stop.load() || Clock::now() >= end) return false;
    std::this_thread::sleep_for(milliseconds(5));
  }
  return true;
}

double MsSince(int64_t publish_time_ns) {
  const int64_t now = std::chrono::duration_cast<std::chrono::nanoseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  return static_cast<double>(now - publish_time_ns) * 1e-6;
}

void Print(const std::string& line) {
  std::fputs((line + "\n").c_str(), stdout);
  std::fflush(stdout);
}

struct Common {
  int domain = 0;
  std::string profiles;
  std::vector<std::string> extra_profiles;
  std::string experiment = "transport_test";
  std::string profile;  // writer or reader profile override

  tr::ParticipantConfig Config(const std::string& name) const {
    tr::ParticipantConfig c;
    c.profiles_file = profiles;
    c.extra_profiles_files = extra_profiles;
    c.domain_id = domain;
    c.name = name;
    return c;
  }
};

void AddCommon(CLI::App* app, Common& c) {
  app->add_option("--domain", c.domain, "DDS domain id")->required();
  app->add_option("--profiles", c.profiles, "XML profiles file")->required();
  app->add_option("--extra-profiles", c.extra_profiles, "further XML profiles files");
  app->add_option("--experiment", c.experiment);
  app->add_option("--profile", c.profile, "writer/reader profile instead of the default");
}

struct WeightsWriterArgs {
  int64_t floats = 1 << 20;
  int64_t first_version = 1;
  int64_t versions = 1;
  int wait_readers = 0;
  int64_t timeout_ms = 10000;
  int64_t hold_ms = 0;
  int64_t period_ms = 0;  // between versions
  bool expect_incompatible = false;
};

int RunWeightsWriter(const Common& c, const WeightsWriterArgs& a) {
  tr::Participant participant(c.Config("weights_writer"));
  tr::WeightsWriterOptions options;
  if (!c.profile.empty()) options.profile = c.profile;
  tr::WeightsWriter writer(participant, options);
  if (a.wait_readers > 0 && !writer.WaitForReaders(a.wait_readers, milliseconds(a.timeout_ms))) {
    Print(fmt::format("error=readers_not_matched matched={}", writer.matched_readers()));
    return 2;
  }
  for (int64_t v = a.first_version; v < a.first_version + a.versions; ++v) {
    const uint32_t crc = writer.Publish(srmt::rollout::SyntheticWeights(c.experiment, v, a.floats));
    Print(fmt::format("published version={} checksum={:08x}", v, crc));
    if (v + 1 < a.first_version + a.versions) SleepFor(a.period_ms);
  }
  Print("published_all=1");
  if (a.expect_incompatible) {
    const bool reported = WaitUntil(
        [&] { return participant.events().Count(tr::EventKind::kOfferedIncompatibleQos) > 0; },
        a.timeout_ms);
    Print(fmt::format("offered_incompatible_qos={}",
                      participant.events().Count(tr::EventKind::kOfferedIncompatibleQos)));
    return reported ? 0 : 1;
  }
  bool acked = true;
  if (a.wait_readers > 0) acked = writer.WaitForAcknowledgments(milliseconds(a.timeout_ms));
  SleepFor(a.hold_ms);
  Print(fmt::format("acked={} offered_incompatible_qos={}", acked ? 1 : 0,
                    participant.events().Count(tr::EventKind::kOfferedIncompatibleQos)));
  return acked ? 0 : 3;
}

struct WeightsReaderArgs {
  int64_t floats = 1 << 20;
  int64_t expect_version = 1;
  int64_t timeout_ms = 10000;
  int64_t linger_ms = 0;
  int64_t follow_until = 0;  // after the first, check every newer version up to this one
  bool expect_incompatible = false;
};

int RunWeightsReader(const Common& c, const WeightsReaderArgs& a) {
  tr::Participant participant(c.Config("weights_reader"));
  tr::WeightsReaderOptions options;
  options.experiment = c.experiment;
  if (!c.profile.empty()) options.profile = c.profile;
  tr::WeightsReader reader(participant, options);
  if (a.expect_incompatible) {
    const bool reported = WaitUntil(
        [&] { return participant.events().Count(tr::EventKind::kRequestedIncompatibleQos) > 0; },
        a.timeout_ms);
    Print(fmt::format("requested_incompatible_qos={} accepted={}",
                      participant.events().Count(tr::EventKind::kRequestedIncompatibleQos),
                      reader.accepted()));
    return reported && reader.accepted() == 0 ? 0 : 1;
  }
  auto first = reader.WaitNewer(0, milliseconds(a.timeout_ms));
  if (first == nullptr) {
    Print(fmt::format("error=no_weights matched={}", reader.matched_writers()));
    return 2;
  }
  const double latency_ms = MsSince(first->publish_time_ns);
  const std::string problem = srmt::rollout::CheckSyntheticWeights(*first, a.floats);
  if (a.follow_until > 0) {
    // Each snapshot is dropped before the next arrives, so the reader recycles its buffer.
    int64_t version = first->version, followed = 1, bad = problem.empty() ? 0 : 1;
    first.reset();
    while (version < a.follow_until && !g_stop.load()) {
      auto w = reader.WaitNewer(version, milliseconds(a.timeout_ms));
      if (w == nullptr || w->version <= version) break;
      version = w->version;
      ++followed;
      if (const std::string p = srmt::rollout::CheckSyntheticWeights(*w, a.floats); !p.empty()) {
        ++bad;
        Print("problem=" + p);
      }
    }
    Print(fmt::format("followed={} last_version={} bad={}", followed, version, bad));
    return version == a.follow_until && bad == 0 ? 0 : 1;
  }
  SleepFor(a.linger_ms);  // anything arriving now would be counted in accepted()
  auto newest = reader.Newest();
  Print(
      fmt::format("first_version={} newest_version={} accepted={} refused={} bytes_ok={} "
                  "latency_ms={:.3f}",
                  first->version, newest->version, reader.accepted(), reader.refused(),
                  problem.empty() ? 1 : 0, latency_ms));
  if (!problem.empty()) Print("problem=" + problem);
  const bool ok = problem.empty() && first->version == a.expect_version &&
                  newest->version == a.expect_version && reader.accepted() == 1;
  return ok ? 0 : 1;
}

// Writes six malformed zero-copy weights blocks (versions 1..6, one defect each), 500 ms
// apart, then a good version 7 through WeightsWriter; prints injected=.
int RunWeightsBlockInjector(const Common& c, const WeightsWriterArgs& a) {
  tr::Participant participant(c.Config("weights_block_injector"));
  tr::DdsWriter<srmt::msg::WeightsBlockPubSubType> raw(
      participant.impl(), std::string(tr::kWeightsTopic) + tr::kBlockTopicSuffix,
      std::string(tr::kWeightsWriterProfile) + tr::kZeroCopySuffix);
  if (!raw.matched().WaitAtLeast(1, milliseconds(a.timeout_ms))) {
    Print("error=no_reader");
    return 2;
  }
  const int64_t n = 1000;
  const std::vector<float> params(n, 0.5f);
  const uint32_t crc = srmt::checkpoint::Crc32c(params.data(), n * sizeof(float));
  int injected = 0;
  for (int defect = 1; defect <= 6; ++defect) {
    eprosima::fastrtps::types::ReturnCode_t rc;
    auto* b = raw.Loan(&rc);
    if (b == nullptr) {
      Print("error=no_loan");
      return 3;
    }
    b->version(defect);
    b->publish_time_ns(0);
    b->total_floats(n);
    b->type_version(srmt::msg::WEIGHTS_BLOCK_TYPE_VERSION);
    b->checksum(crc);
    b->part(0);
    b->num_parts(1);
    b->part_floats(static_cast<uint32_t>(n));
    b->config_bytes(2);
    b->experiment().fill('\0');
    std::copy(c.experiment.begin(), c.experiment.end(), b->experiment().begin());
    b->publisher().fill('\0');
    std::copy_n("{}", 2, b->model_config().begin());
    std::copy(params.begin(), params.end(), b->data().begin());
    switch (defect) {
      case 1:
        b->type_version(99);
        break;  // another block layout
      case 2:
        b->part(3);
        break;  // part outside 0..n-1
      case 3:
        b->part_floats(n + 1);
        break;  // more floats than the set has
      case 4:
        b->experiment().fill('x');
        break;  // name without its NUL
      case 5:
        b->config_bytes(1u << 20);
        break;  // config larger than its field
      case 6:
        b->checksum(crc ^ 1u);
        break;  // bytes that do not match the CRC
    }
    if (raw.Write(*b) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      raw.Discard(b);
      Print("error=write_failed");
      return 3;
    }
    ++injected;
    SleepFor(500);  // its own batch at the reader: a valid newer block would hide a bad CRC
  }
  tr::WeightsWriter writer(participant);
  writer.Publish(srmt::rollout::SyntheticWeights(c.experiment, 7, a.floats));
  writer.WaitForReaders(1, milliseconds(a.timeout_ms));
  writer.WaitForAcknowledgments(milliseconds(a.timeout_ms));
  Print(fmt::format("injected={}", injected));
  SleepFor(a.hold_ms);
  return 0;
}

struct TrajWriterArgs {
  srmt::rollout::ChunkShape shape = srmt::rollout::kSyntheticChunkShape;
  int64_t chunks = 10;
  int32_t worker = 7;
  int32_t env = 3;
  int64_t push_bound_ms = 10000;
  int64_t timeout_ms = 10000;
  int64_t ack_timeout_ms = 10000;
  int wait_readers = 1;
  bool allow_drops = false;
  int64_t progress_every = 0;  // print pushed=K every this many chunks (0: never)
};

int RunTrajWriter(const Common& c, const TrajWriterArgs& a) {
  tr::Participant participant(c.Config("trajectory_writer"));
  tr::TrajectoryWriterOptions options;
  if (!c.profile.empty()) options.profile = c.profile;
  options.push_bound = milliseconds(a.push_bound_ms);
  tr::TrajectoryWriter writer(participant, options);
  if (a.wait_readers > 0 && !writer.WaitForReaders(a.wait_readers, milliseconds(a.timeout_ms))) {
    Print(fmt::format("error=readers_not_matched matched={}", writer.matched_readers()));
    return 2;
  }
  double max_push_ms = 0.0;
  int64_t failed = 0;
  for (int64_t s = 0; s < a.chunks && !g_stop.load(); ++s) {
    auto chunk = srmt::rollout::SyntheticChunk(c.experiment, a.worker, a.env, s, a.shape);
    const auto start = Clock::now();
    if (!writer.Push(std::move(chunk), &g_stop)) ++failed;
    if (a.progress_every > 0 && (s + 1) % a.progress_every == 0)
      Print(fmt::format("pushed={}", s + 1));
    max_push_ms = std::max(max_push_ms,
                           std::chrono::duration<double, std::milli>(Clock::now() - start).count());
  }
  const bool acked = writer.WaitForAcknowledgments(milliseconds(a.ack_timeout_ms));
  const auto st = writer.stats();
  Print(fmt::format(
      "sent={} dropped={} retries={} failed={} max_push_ms={:.1f} acked={} "
      "chunk_dropped_events={} zero_copy={}",
      st.sent, st.dropped, st.retries, failed, max_push_ms, acked ? 1 : 0,
      participant.events().Count(tr::EventKind::kChunkDropped), writer.zero_copy() ? 1 : 0));
  if (a.allow_drops) return 0;
  return failed == 0 && st.sent == a.chunks && acked ? 0 : 1;
}

// Writes seven malformed zero-copy trajectory blocks (one defect each), 200 ms apart, then a
// good chunk (sequence 0) as a raw block and a good one (sequence 1) through TrajectoryWriter;
// prints injected=.
int RunTrajBlockInjector(const Common& c, const TrajWriterArgs& a) {
  using Block = srmt::msg::TrajectoryBlock;
  tr::Participant participant(c.Config("trajectory_block_injector"));
  tr::DdsWriter<srmt::msg::TrajectoryBlockPubSubType> raw(
      participant.impl(), std::string(tr::kTrajectoryTopic) + tr::kBlockTopicSuffix,
      std::string(tr::kTrajectoryWriterProfile) + tr::kZeroCopySuffix);
  if (!raw.matched().WaitAtLeast(1, milliseconds(a.timeout_ms))) {
    Print("error=no_reader");
    return 2;
  }
  const auto encoded = [](const tr::TrajectoryMessage& m) {
    tr::ChunkEncoder e(m);
    std::vector<uint8_t> bytes(e.bytes());
    e.Next(bytes.data(), bytes.size());
    return bytes;
  };
  auto good = srmt::rollout::SyntheticChunk(c.experiment, a.worker, a.env, 0, a.shape);
  good.type_version = srmt::msg::TRAJECTORY_TYPE_VERSION;
  const std::vector<uint8_t> bytes = encoded(good);
  // Two blocks' worth: observations padded past TRAJECTORY_BLOCK_BYTES.
  auto big = good;
  big.observations.resize(srmt::msg::TRAJECTORY_BLOCK_BYTES / 4 + 1000);
  const std::vector<uint8_t> big_bytes = encoded(big);
  int injected = 0;
  const auto send = [&](int64_t chunk, uint32_t part, uint32_t parts,
                        const std::vector<uint8_t>& data, uint64_t offset, uint64_t n,
                        uint64_t chunk_bytes, uint32_t type_version) {
    eprosima::fastrtps::types::ReturnCode_t rc;
    Block* b = raw.Loan(&rc);
    if (b == nullptr) return false;
    b->chunk(chunk);
    b->chunk_bytes(chunk_bytes);
    b->type_version(type_version);
    b->part(part);
    b->num_parts(parts);
    b->part_bytes(static_cast<uint32_t>(n));
    b->window(1);
    b->reserved(0);
    std::copy_n(data.begin() + static_cast<std::ptrdiff_t>(offset),
                std::min<uint64_t>(n, data.size() - offset), b->data().begin());
    if (raw.Write(*b) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      raw.Discard(b);
      return false;
    }
    SleepFor(200);
    return true;
  };
  const uint32_t v = srmt::msg::TRAJECTORY_BLOCK_TYPE_VERSION;
  const uint64_t n = bytes.size();
  std::vector<uint8_t> bad_magic = bytes;
  bad_magic[0] ^= 0xff;
  const uint64_t block = srmt::msg::TRAJECTORY_BLOCK_BYTES;
  bool ok = send(0, 0, 1, bytes, 0, n, n, 99)                    // another block layout
            && send(1, 3, 1, bytes, 0, n, n, v)                  // part outside 0..n-1
            && send(2, 0, 1, bytes, 0, n - 8, n, v)              // part size that is not its own
            && send(3, 0, 1, bytes, 0, n, uint64_t{1} << 31, v)  // chunk past the reader's bound
            && send(4, 0, 1, bad_magic, 0, n, n, v)              // not an encoded chunk
            && send(5, 1, 2, big_bytes, block, big_bytes.size() - block, big_bytes.size(),
                    v)                                                   // a part without its first
            && send(6, 0, 2, big_bytes, 0, block, big_bytes.size(), v);  // ... and one whose
                                                                         // second never comes
  injected = ok ? 7 : injected;
  ok = ok && send(7, 0, 1, bytes, 0, n, n, v);  // good: sequence 0
  if (!ok) {
    Print("error=write_failed");
    return 3;
  }
  tr::TrajectoryWriterOptions options;
  options.push_bound = milliseconds(a.push_bound_ms);
  tr::TrajectoryWriter writer(participant, options);
  if (!writer.WaitForReaders(1, milliseconds(a.timeout_ms)) ||
      !writer.Push(srmt::rollout::SyntheticChunk(c.experiment, a.worker, a.env, 1, a.shape))) {
    Print("error=push_failed");
    return 3;
  }
  Print(fmt::format("injected={}", injected));
  SleepFor(a.ack_timeout_ms);
  return 0;
}

struct TrajReaderArgs {
  srmt::rollout::ChunkShape shape = srmt::rollout::kSyntheticChunkShape;
  int64_t chunks = 10;
  int64_t timeout_ms = 10000;
  int64_t take_delay_ms = 0;
  int64_t stop_after = -1;  // take this many, then stop taking for hold_ms
  int64_t hold_ms = 0;
};

int RunTrajReader(const Common& c, const TrajReaderArgs& a) {
  tr::Participant participant(c.Config("trajectory_reader"));
  tr::TrajectoryReaderOptions options;
  options.experiment = c.experiment;
  if (!c.profile.empty()) options.profile = c.profile;
  tr::TrajectoryReader reader(participant, options);
  Print("reader_ready=1");
  int64_t received = 0, bad = 0, out_of_order = 0;
  int64_t expected = 0;
  double max_latency_ms = 0.0;
  const int64_t want = a.stop_after >= 0 ? a.stop_after : a.chunks;
  auto last = Clock::now();
  while (received < want && !g_stop.load() && Clock::now() - last < milliseconds(a.timeout_ms)) {
    auto chunk = reader.Take(milliseconds(100));  // short, so a stop signal is seen soon
    if (!chunk) continue;
    last = Clock::now();
    max_latency_ms = std::max(max_latency_ms, MsSince(chunk->publish_time_ns));
    if (chunk->sequence_number != expected) ++out_of_order;
    expected = chunk->sequence_number + 1;
    if (const std::string p = srmt::rollout::CheckSyntheticChunk(*chunk, a.shape); !p.empty()) {
      ++bad;
      Print("problem=" + p);
    }
    ++received;
    SleepFor(a.take_delay_ms);
  }
  if (a.stop_after >= 0) SleepFor(a.hold_ms);
  const auto st = reader.stats();
  Print(
      fmt::format("received={} bad={} out_of_order={} missing={} sample_lost={} refused={} "
                  "max_latency_ms={:.3f} zero_copy={}",
                  received, bad, out_of_order, st.missing,
                  participant.events().Count(tr::EventKind::kSampleLost), st.refused,
                  max_latency_ms, reader.zero_copy() ? 1 : 0));
  return received == want && bad == 0 && out_of_order == 0 && st.missing == 0 ? 0 : 1;
}

struct StatusArgs {
  int64_t period_ms = 200;
  int64_t beats = 100;
  int64_t timeout_ms = 10000;
};

// Heartbeats (status) and a metrics sample every period, `beats` times.
int RunStatusWriter(const Common& c, const StatusArgs& a) {
  tr::Participant participant(c.Config("status_writer"));
  tr::StatusWriter status(participant);
  tr::MetricsWriter metrics(participant);
  const tr::ProcessIdentity me = tr::ThisProcess(c.experiment, "actor");
  for (int64_t beat = 0; beat < a.beats && !g_stop.load(); ++beat) {
    tr::StatusMessage s;
    s.from = me;
    s.state = "running";
    s.heartbeat = beat;
    s.counters = {{"chunks_sent", 10 * beat}, {"chunks_dropped", 0}};
    status.Publish(s);
    tr::MetricsMessage m;
    m.from = me;
    m.step = beat;
    m.values = {{"env_steps_per_s", 1000.0 + static_cast<double>(beat)}};
    metrics.Publish(m);
    Print(fmt::format("beat={}", beat));
    SleepFor(a.period_ms);
  }
  return 0;
}

// Waits for a live status writer (and its heartbeat and metrics), then for it to stop being
// alive by its lease; prints what it saw.
int RunStatusReader(const Common& c, const StatusArgs& a) {
  tr::Participant participant(c.Config("status_reader"));
  tr::StatusReader status(participant);
  tr::MetricsReader metrics(participant);
  Print("reader_ready=1");
  auto beat = status.Take(milliseconds(a.timeout_ms));
  auto metric = metrics.Take(milliseconds(a.timeout_ms));
  const bool alive = WaitUntil([&] { return status.alive_writers() > 0; }, a.timeout_ms);
  if (!beat || !metric || !alive) {
    Print(fmt::format("error=no_heartbeat alive_writers={}", status.alive_writers()));
    return 2;
  }
  Print(fmt::format("alive=1 role={} pid={} state={} counters={} metric={}={}", beat->from.role,
                    beat->from.pid, beat->state, beat->counters.size(),
                    metric->values.empty() ? "" : metric->values[0].first,
                    metric->values.empty() ? 0.0 : metric->values[0].second));
  const auto lost_since = Clock::now();
  const bool gone = WaitUntil([&] { return status.alive_writers() == 0; }, a.timeout_ms);
  const double after_ms =
      std::chrono::duration<double, std::milli>(Clock::now() - lost_since).count();
  Print(fmt::format("not_alive_reported={} liveliness_events={} waited_ms={:.0f}", gone ? 1 : 0,
                    participant.events().Count(tr::EventKind::kLivelinessChanged), after_ms));
  return gone ? 0 : 1;
}

void AddShape(CLI::App* app, srmt::rollout::ChunkShape& s) {
  app->add_option("--rollout", s.rollout);
  app->add_option("--agents", s.num_agents);
  app->add_option("--hidden", s.hidden_size);
  app->add_option("--history", s.history_len);
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  CLI::App app{"SRMT transport test peer"};
  app.require_subcommand(1);
  Common common;
  WeightsWriterArgs ww;
  WeightsReaderArgs wr;
  TrajWriterArgs tw;
  TrajReaderArgs trd;

  CLI::App* w = app.add_subcommand("weights-writer", "publish synthetic weights versions");
  AddCommon(w, common);
  w->add_option("--floats", ww.floats);
  w->add_option("--first-version", ww.first_version);
  w->add_option("--versions", ww.versions);
  w->add_option("--wait-readers", ww.wait_readers);
  w->add_option("--timeout-ms", ww.timeout_ms);
  w->add_option("--hold-ms", ww.hold_ms, "stay alive this long after publishing");
  w->add_option("--period-ms", ww.period_ms, "pause between versions");
  w->add_flag("--expect-incompatible", ww.expect_incompatible,
              "wait for an offered-incompatible-QoS report instead");

  CLI::App* inj = app.add_subcommand("weights-block-injector",
                                     "six malformed zero-copy weights blocks, then version 7");
  AddCommon(inj, common);
  inj->add_option("--floats", ww.floats);
  inj->add_option("--timeout-ms", ww.timeout_ms);
  inj->add_option("--hold-ms", ww.hold_ms);

  CLI::App* r = app.add_subcommand("weights-reader", "receive and check the newest weights");
  AddCommon(r, common);
  r->add_option("--floats", wr.floats);
  r->add_option("--expect-version", wr.expect_version);
  r->add_option("--timeout-ms", wr.timeout_ms);
  r->add_option("--linger-ms", wr.linger_ms, "after the first weights, watch for more");
  r->add_option("--follow-until", wr.follow_until, "check every newer version up to this");
  r->add_flag("--expect-incompatible", wr.expect_incompatible);

  CLI::App* t = app.add_subcommand("trajectory-writer", "push synthetic chunks");
  AddCommon(t, common);
  AddShape(t, tw.shape);
  t->add_option("--chunks", tw.chunks);
  t->add_option("--push-bound-ms", tw.push_bound_ms);
  t->add_option("--timeout-ms", tw.timeout_ms);
  t->add_option("--ack-timeout-ms", tw.ack_timeout_ms);
  t->add_option("--wait-readers", tw.wait_readers, "readers to wait for before pushing");
  t->add_flag("--allow-drops", tw.allow_drops);
  t->add_option("--progress-every", tw.progress_every);

  CLI::App* tinj = app.add_subcommand("trajectory-block-injector",
                                      "seven malformed zero-copy trajectory blocks, then 2 chunks");
  AddCommon(tinj, common);
  AddShape(tinj, tw.shape);
  tinj->add_option("--timeout-ms", tw.timeout_ms);
  tinj->add_option("--hold-ms", tw.ack_timeout_ms, "stay alive this long after the last chunk");

  CLI::App* u = app.add_subcommand("trajectory-reader", "take and check chunks");
  AddCommon(u, common);
  AddShape(u, trd.shape);
  u->add_option("--chunks", trd.chunks);
  u->add_option("--timeout-ms", trd.timeout_ms);
  u->add_option("--take-delay-ms", trd.take_delay_ms);
  u->add_option("--stop-after", trd.stop_after);
  u->add_option("--hold-ms", trd.hold_ms);

  StatusArgs sa;
  CLI::App* sw = app.add_subcommand("status-writer", "publish heartbeats and metrics");
  AddCommon(sw, common);
  sw->add_option("--period-ms", sa.period_ms);
  sw->add_option("--beats", sa.beats);
  CLI::App* sr = app.add_subcommand("status-reader", "watch a status writer live and die");
  AddCommon(sr, common);
  sr->add_option("--timeout-ms", sa.timeout_ms);

  CLI11_PARSE(app, argc, argv);
  try {
    if (sw->parsed()) return RunStatusWriter(common, sa);
    if (sr->parsed()) return RunStatusReader(common, sa);
    if (w->parsed()) return RunWeightsWriter(common, ww);
    if (inj->parsed()) return RunWeightsBlockInjector(common, ww);
    if (r->parsed()) return RunWeightsReader(common, wr);
    if (t->parsed()) return RunTrajWriter(common, tw);
    if (tinj->parsed()) return RunTrajBlockInjector(common, tw);
    return RunTrajReader(common, trd);
  } catch (const std::exception& e) {
    Print(fmt::format("error={}", e.what()));
    return 4;
  }
}
