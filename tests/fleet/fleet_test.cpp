// The fleet as real processes over loopback (local.xml, a DDS domain of this test process):
// srmt_learner + 2 srmt_actor train Bottleneck short corridors to CSR >= 0.9 (evaluated on the
// final weights); a SIGKILLed actor leaves the learner training and a restarted one rejoins on
// the newest weights; twelve SIGKILLs in a row take nobody else down; an actor goes on serving
// a learner restarted after SIGKILL; malformed chunks from a hostile publisher are refused and
// counted while training goes on.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "actor/srmt_policy.hpp"
#include "common/model/checkpoint.hpp"
#include "env_server/eval/eval_sets.hpp"
#include "env_server/eval/evaluation.hpp"
#include "tests/transport/child_process.hpp"

namespace srmt {
namespace {

using srmt::testing::ChildProcess;
using srmt::testing::Eventually;
using std::chrono::milliseconds;
using std::chrono::seconds;

const std::string kLearner = SRMT_LEARNER_BIN;
const std::string kActor = SRMT_ACTOR_BIN;
const std::string kInjector = SRMT_INJECTOR_BIN;
const std::string kDeafLearner = SRMT_DEAF_LEARNER_BIN;
const std::string kConfig = std::string(SRMT_CONFIG_DIR) + "/bottleneck-directional-srmt.yaml";
const std::string kProfiles = std::string(SRMT_DDS_PROFILES_DIR) + "/local.xml";

// Each test runs in a process of its own (gtest_discover_tests): a domain from the pid, apart
// from the transport tests' (1 + pid % 230).
int TestDomain() { return testing::TestDomain(115); }

void RemoveDomainShmFiles(int domain) {
  const int first = 7400 + 250 * domain;
  for (int port = first; port < first + 250; ++port) {
    const std::string base = "/dev/shm/fastrtps_port" + std::to_string(port);
    std::error_code ignored;
    std::filesystem::remove(base, ignored);
    std::filesystem::remove(base + "_el", ignored);
    std::filesystem::remove("/dev/shm/sem.fastrtps_port" + std::to_string(port) + "_mutex",
                            ignored);
  }
}

int64_t Int(const std::string& s, int64_t fallback = -1) {
  try {
    return s.empty() ? fallback : std::stoll(s);
  } catch (...) {
    return fallback;
  }
}

// Polls `f` every 200 ms for at most `timeout`.
class FleetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("srmt_fleet_" + std::to_string(getpid()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    domain_ = std::to_string(TestDomain());
  }
  void TearDown() override {
    processes_.clear();  // kills whatever still runs
    if (HasFailure()) {
      for (const auto& f : std::filesystem::directory_iterator(dir_)) {
        if (f.path().extension() != ".log") continue;
        std::ifstream in(f.path());
        std::cout << "---- " << f.path().filename() << " (last lines)\n";
        std::vector<std::string> lines;
        for (std::string l; std::getline(in, l);) lines.push_back(l);
        for (size_t i = lines.size() > 40 ? lines.size() - 40 : 0; i < lines.size(); ++i)
          std::cout << lines[i] << "\n";
      }
    }
    std::filesystem::remove_all(dir_);
    RemoveDomainShmFiles(TestDomain());
#ifdef SRMT_FASTDDS_TOOL
    // Segments and port files of processes that did not exit cleanly (the SIGKILLed actor).
    const std::string clean = std::string(SRMT_FASTDDS_TOOL) + " shm clean > /dev/null 2>&1";
    EXPECT_EQ(std::system(clean.c_str()), 0);
#endif
  }

  // The tests/learner/trainer settings; `workers` actors share each version's batch.
  std::vector<std::string> Common(int workers) const {
    return {"--config",     kConfig,
            "--set",        "env.bottleneck_min_length=3",
            "--set",        "env.bottleneck_max_length=8",
            "--set",        "sampling.batch_size=2048",
            "--set",        "sampling.num_batches_per_epoch=4",
            "--set",        "sampling.num_workers=" + std::to_string(workers),
            "--set",        "sampling.num_envs_per_worker=32",
            "--set",        "sampling.shuffle_minibatches=true",
            "--set",        "experiment.seed=1",
            "--experiment", "fleet-test",
            "--domain",     domain_,
            "--profile",    kProfiles};
  }
  ChildProcess& Start(const std::string& log, std::vector<std::string> argv) {
    processes_.push_back(
        std::make_unique<ChildProcess>(std::move(argv), (dir_ / (log + ".log")).string()));
    return *processes_.back();
  }
  // `program`: srmt_learner, or the test's fleet_deaf_learner with its fault's argument.
  ChildProcess& Learner(int workers, std::vector<std::string> extra,
                        const std::string& name = "learner",
                        std::vector<std::string> program = {kLearner}) {
    std::vector<std::string> argv = std::move(program);
    for (auto& a : Common(workers)) argv.push_back(a);
    argv.insert(argv.end(), {"--run-dir", (dir_ / name).string(), "--progress-every", "1"});
    for (auto& a : extra) argv.push_back(a);
    return Start(name, argv);
  }
  // `patience`: --sync-patience; long where a run must repeat the in-process one (an actor
  // that stops waiting collects extra chunks, which changes the batches).
  ChildProcess& Actor(int workers, int id, const std::string& log,
                      const std::string& patience = "2", std::vector<std::string> extra = {}) {
    std::vector<std::string> argv = {kActor};
    for (auto& a : Common(workers)) argv.push_back(a);
    argv.insert(argv.end(),
                {"--worker-id", std::to_string(id), "--learner-timeout", "30", "--sync-patience",
                 patience, "--progress-every", "2", "--run-dir", (dir_ / log).string()});
    argv.insert(argv.end(), extra.begin(), extra.end());
    return Start(log, argv);
  }
  nlohmann::json Json(const std::string& name) const {
    std::ifstream in(dir_ / "learner" / name);
    return nlohmann::json::parse(in);
  }

  std::filesystem::path dir_;
  std::string domain_;
  std::vector<std::unique_ptr<ChildProcess>> processes_;
};

TEST_F(FleetTest, LearnerAndTwoActorsReachCsr90) {
  ChildProcess& learner = Learner(2, {"--max-env-steps", "1200000", "--max-seconds", "300"});
  // With nobody giving up on waiting, the fleet trains on the same batches in the same order
  // as srmt_train in one process (the `learning` test's run), bit for bit.
  ChildProcess& a0 = Actor(2, 0, "actor0", "120");
  ChildProcess& a1 = Actor(2, 1, "actor1", "120");
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(learner.Wait(seconds(330)), 0) << learner.Output();
  const double seconds_taken =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Actors end when the learner announces it finished.
  EXPECT_EQ(a0.Wait(seconds(30)), 0) << a0.Output();
  EXPECT_EQ(a1.Wait(seconds(30)), 0) << a1.Output();
  EXPECT_TRUE(a0.WaitForOutput("learner finished", milliseconds(10)));
  const nlohmann::json summary = Json("summary.json");
  const nlohmann::json fleet = Json("fleet.json");
  std::cout << "fleet run: " << summary.dump() << "\nchunks: " << fleet.dump() << "\n("
            << seconds_taken << " s)\n";
  EXPECT_GE(summary["agent_steps"].get<int64_t>(), 1'200'000);
  EXPECT_EQ(fleet["rejected_chunks"].get<int64_t>(), 0);
  EXPECT_EQ(fleet["workers"].size(), 2u);

  const auto model =
      model::LoadCheckpoint<float>((dir_ / "learner" / "final.safetensors").string());
  env::EnvConfig base;
  base.observation_type = env::ObservationType::kSrmt;
  base.reward_type = env::RewardType::kDirectional;
  const auto instances = env::BottleneckInstances({3, 4, 5, 6, 7, 8}, 20, base);
  env::EvalOptions eval;
  eval.num_threads = 2;
  auto params = std::make_shared<const std::vector<float>>(model.params());
  const auto episodes = env::RunEvaluation(
      instances, actor::SrmtPolicyFactory(model.config(), params, false, /*seed=*/7), eval);
  env::PrintTable(std::cout, env::Summarize(instances, episodes));
  double csr = 0.0;
  for (const auto& e : episodes) csr += e.metrics.csr;
  csr /= double(episodes.size());
  std::cout << "evaluation CSR of the fleet's final weights (sampled, L=3..8, 20 seeds): " << csr
            << "\n";
  EXPECT_GE(csr, 0.9);
}

TEST_F(FleetTest, KilledActorLeavesLearnerTrainingAndRestartedActorRejoins) {
  ChildProcess& learner = Learner(2, {"--max-env-steps", "100000000", "--max-seconds", "150"});
  Actor(2, 0, "actor0");
  ChildProcess* a1 = &Actor(2, 1, "actor1");
  auto version = [&] { return Int(learner.Value("version")); };
  ASSERT_TRUE(Eventually([&] { return version() >= 3; }, seconds(60))) << learner.Output();
  a1->Kill();
  const int64_t at_kill = version();
  // The survivor alone: after --sync-patience it collects past its share, updates go on.
  ASSERT_TRUE(Eventually([&] { return version() >= at_kill + 3; }, seconds(60)))
      << "learner stalled at v" << version() << " after the kill at v" << at_kill;
  const int64_t at_restart = version();
  ChildProcess& again = Actor(2, 1, "actor1-restarted");
  ASSERT_TRUE(again.WaitForOutput("first_weights=", seconds(30))) << again.Output();
  const int64_t first = Int(again.Value("first_weights"));
  EXPECT_GE(first, at_restart) << "a late joiner must start on the newest weights";
  const int64_t at_rejoin = version();
  ASSERT_TRUE(Eventually([&] { return version() >= at_rejoin + 3; }, seconds(60)));
  learner.Terminate();
  EXPECT_EQ(learner.Wait(seconds(30)), 0) << learner.Output();
  EXPECT_TRUE(std::filesystem::exists(dir_ / "learner" / "final.safetensors"));
  EXPECT_TRUE(again.WaitForOutput("done (learner finished)", seconds(30))) << again.Output();
  EXPECT_EQ(again.Wait(seconds(10)), 0);
  std::ifstream summary_in(dir_ / "actor1-restarted" / "actor-1.json");
  const nlohmann::json rejoined = nlohmann::json::parse(summary_in);
  const nlohmann::json fleet = Json("fleet.json");
  std::cout << "chunks: " << fleet.dump() << "\nkilled at v" << at_kill << ", restarted at v"
            << at_restart << " (its first weights v" << first << "), final v"
            << Json("summary.json")["version"] << "\n";
  std::cout << "restarted actor: " << rejoined.dump() << "\n";
  EXPECT_GT(rejoined["chunks_sent"].get<int64_t>(), 0);
  EXPECT_EQ(rejoined["sessions"].get<int64_t>(), 1);
  EXPECT_GT(fleet["workers"]["1"]["chunks"].get<int64_t>(),
            rejoined["chunks_sent"].get<int64_t>() - 1);
  EXPECT_EQ(fleet["rejected_chunks"].get<int64_t>(), 0);
}

// SIGKILL at any moment, again and again: an actor killed while it holds a lock its peers
// share must not take them down. With Fast DDS 2.9.1's data-sharing (local-zero-copy.xml) a
// learner aborted at the 12th of 40 such kills ("Interprocess mutex timeout ... owner died");
// local.xml's shared-memory transport survives them (docs/transport.md#a-killed-peer).
TEST_F(FleetTest, RepeatedSigkillsOfAnActorNeverTakeTheLearnerOrTheOtherActorDown) {
  ChildProcess& learner = Learner(2, {"--max-env-steps", "100000000", "--max-seconds", "200"});
  ChildProcess& survivor = Actor(2, 0, "actor0");
  auto version = [&] { return Int(learner.Value("version")); };
  ASSERT_TRUE(Eventually([&] { return version() >= 2; }, seconds(60))) << learner.Output();
  const int64_t at_first_kill = version();
  constexpr int kKills = 12;
  for (int i = 0; i < kKills; ++i) {
    ChildProcess& victim = Actor(2, 1, "actor1-" + std::to_string(i));
    ASSERT_TRUE(victim.WaitForOutput("first_weights=", seconds(30))) << victim.Output();
    // Mid-stream, at a different moment each time: 0.1 to 1.2 s of chunks and weights.
    std::this_thread::sleep_for(milliseconds(100 + 370 * (i % 4)));
    victim.Kill();
    std::this_thread::sleep_for(milliseconds(300));
    ASSERT_TRUE(learner.Running()) << "kill " << i + 1 << " took the learner down:\n"
                                   << learner.Output();
    ASSERT_TRUE(survivor.Running()) << "kill " << i + 1 << " took actor 0 down:\n"
                                    << survivor.Output();
  }
  // A lock a dead process left held times out after a second; the survivors are still training.
  const int64_t after_kills = version();
  ASSERT_TRUE(Eventually([&] { return version() >= after_kills + 2; }, seconds(60)))
      << "learner stalled at v" << version();
  EXPECT_TRUE(learner.Running());
  EXPECT_TRUE(survivor.Running());
  std::cout << kKills << " SIGKILLs of actor 1 between v" << at_first_kill << " and v"
            << after_kills << "; learner at v" << version() << "\n";
  learner.Terminate();
  EXPECT_EQ(learner.Wait(seconds(30)), 0) << learner.Output();
  EXPECT_TRUE(std::filesystem::exists(dir_ / "learner" / "final.safetensors"));
  EXPECT_TRUE(survivor.WaitForOutput("done (learner finished)", seconds(30))) << survivor.Output();
  EXPECT_EQ(survivor.Wait(seconds(10)), 0) << survivor.Output();
}

// A stopped actor (SIGSTOP, as a swapped-out or debugged process) does not stall the fleet: the
// other one waits out its patience once, then collects without waiting for a few versions, so
// updates do not each cost a patience; the learner's progress line names the silent worker.
TEST_F(FleetTest, StoppedActorDoesNotStallTheLearner) {
  ChildProcess& learner = Learner(2, {"--max-env-steps", "100000000", "--max-seconds", "150"});
  Actor(2, 0, "actor0");
  ChildProcess& a1 = Actor(2, 1, "actor1");
  auto version = [&] { return Int(learner.Value("version")); };
  ASSERT_TRUE(Eventually([&] { return version() >= 3; }, seconds(60))) << learner.Output();
  a1.Signal(SIGSTOP);
  const auto stopped_at = std::chrono::steady_clock::now();
  const int64_t at_stop = version();
  // Patience (2 s) runs out once; then 8 versions come without a patience each.
  ASSERT_TRUE(Eventually([&] { return version() >= at_stop + 1; }, seconds(30)));
  const int64_t from = version();
  const auto t0 = std::chrono::steady_clock::now();
  constexpr int kVersions = 6;
  ASSERT_TRUE(Eventually([&] { return version() >= from + kVersions; }, seconds(60)))
      << "learner stalled at v" << version();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << kVersions << " versions with actor 1 stopped took " << took << " s (v" << from
            << " -> v" << version() << ")\n";
  EXPECT_LT(took, kVersions * 2.0) << "each update waited out the 2 s patience";
  EXPECT_TRUE(learner.WaitForOutput("w1 0/s (silent", seconds(10))) << learner.Output();
  const double stopped_for =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - stopped_at).count();
  a1.Signal(SIGCONT);
  // Back: actor 1 sends again (its stale chunks are dropped for policy lag) and is not silent.
  const int64_t at_cont = version();
  ASSERT_TRUE(Eventually([&] { return version() >= at_cont + 3; }, seconds(60)));
  ASSERT_TRUE(Eventually(
      [&] {
        const std::string out = learner.Output();
        const size_t last = out.rfind("[fleet");
        if (last == std::string::npos) return false;
        const std::string line = out.substr(last, out.find('\n', last) - last);
        return line.find("workers sending 2 ") != std::string::npos &&
               line.find("(silent") == std::string::npos;
      },
      seconds(30)))
      << learner.Output();
  std::cout << "actor 1 was stopped for " << stopped_for << " s\n";
  learner.Terminate();
  EXPECT_EQ(learner.Wait(seconds(30)), 0) << learner.Output();
}

// A learner gone deaf (its trajectory reader deleted 8 s in, by fault injection: nothing is
// delivered any more while status and metrics still flow, as in the soak of docs/operations.md)
// sees live actors that keep collecting and no chunk delivered, replaces the reader with one
// on a new participant, says so, counts it, and trains on.
TEST_F(FleetTest, DeafLearnerHealsItself) {
  // The learner's trajectory reader goes deaf 8 s in (fleet_deaf_learner).
  ChildProcess& learner =
      Learner(1, {"--max-env-steps", "100000000", "--max-seconds", "150", "--heal-deaf-after", "5"},
              "learner", {kDeafLearner, "8"});
  // As in the soak, the actor keeps working and drops what it cannot send (its push bound
  // short here, so that a drop comes every second rather than every 30 s).
  Actor(1, 0, "actor0", "2", {"--push-bound", "1"});
  auto version = [&] { return Int(learner.Value("version")); };
  ASSERT_TRUE(Eventually([&] { return version() >= 3; }, seconds(60))) << learner.Output();
  ASSERT_TRUE(learner.WaitForOutput("learner: deaf for", seconds(60))) << learner.Output();
  const int64_t at_heal = version();
  ASSERT_TRUE(Eventually([&] { return version() >= at_heal + 3; }, seconds(60)))
      << "no update after the heal (v" << version() << ")";
  learner.Terminate();
  EXPECT_EQ(learner.Wait(seconds(30)), 0) << learner.Output();
  const nlohmann::json fleet = Json("fleet.json");
  std::cout << "healed at v" << at_heal << ", final v" << Json("summary.json")["version"] << "; "
            << fleet.dump() << "\n";
  EXPECT_EQ(fleet["reader_heals"].get<int64_t>(), 1);
  EXPECT_GT(fleet["reader_deliveries"].get<int64_t>(), 0);
}

TEST_F(FleetTest, ActorServesARestartedLearner) {
  ChildProcess& first = Learner(1, {"--max-seconds", "120"});
  ChildProcess& actor = Actor(1, 0, "actor0");
  ASSERT_TRUE(Eventually([&] { return Int(first.Value("version")) >= 2; }, seconds(60)))
      << first.Output();
  first.Kill();
  ChildProcess& second = Learner(1, {"--max-seconds", "120"}, "learner2");
  // The actor sees a new learner process and starts over on its weights (version 0). Its
  // first rollout of the new session ends with pushes that wait, like every push since the
  // kill, for the killed learner's reader to go (its participant lease: 20 s after the kill),
  // so "session=2" comes about 20 s after the kill: 20 s from here raced that lease.
  ASSERT_TRUE(actor.WaitForOutput("session=2", seconds(45))) << actor.Output();
  EXPECT_EQ(Int(actor.Value("first_weights")), 0);
  // Its chunks reach the new learner once Fast DDS drops the killed one's reader (participant
  // lease, 20 s by default); then training goes on.
  ASSERT_TRUE(Eventually([&] { return Int(second.Value("version")) >= 2; }, seconds(60)))
      << second.Output();
  second.Terminate();
  EXPECT_EQ(second.Wait(seconds(30)), 0) << second.Output();
  EXPECT_TRUE(actor.WaitForOutput("done (learner finished)", seconds(20))) << actor.Output();
  EXPECT_EQ(actor.Wait(seconds(10)), 0);
  EXPECT_TRUE(actor.WaitForOutput("2 learner session(s)", milliseconds(10))) << actor.Output();
}

TEST_F(FleetTest, MalformedChunksAreRejectedCountedAndTrainingContinues) {
  ChildProcess& learner = Learner(1, {"--max-env-steps", "100000000", "--max-seconds", "120"});
  Actor(1, 0, "actor0");
  auto version = [&] { return Int(learner.Value("version")); };
  ASSERT_TRUE(Eventually([&] { return version() >= 2; }, seconds(60))) << learner.Output();
  ChildProcess& injector =
      Start("injector", {kInjector, "--profile", kProfiles, "--domain", domain_, "--experiment",
                         "fleet-test", "--count", "3", "--episodes", "200"});
  ASSERT_EQ(injector.Wait(seconds(60)), 0) << injector.Output();
  const int64_t injected = Int(injector.Value("injected"));
  EXPECT_EQ(Int(injector.Value("episodes")), 200);
  EXPECT_EQ(injected, 39);
  ASSERT_TRUE(
      Eventually([&] { return Int(learner.Value("rejected"), 0) >= injected; }, seconds(20)))
      << learner.Output();
  const int64_t after = version();
  ASSERT_TRUE(Eventually([&] { return version() >= after + 2; }, seconds(60)))
      << "training stopped after the injection";
  learner.Terminate();
  EXPECT_EQ(learner.Wait(seconds(30)), 0) << learner.Output();
  const nlohmann::json fleet = Json("fleet.json");
  std::cout << "chunks: " << fleet.dump() << "\n";
  EXPECT_EQ(fleet["rejected_chunks"].get<int64_t>(), 39);
  for (const char* kind : {"experiment", "header", "shape", "size", "non_finite", "action", "flag",
                           "log_prob", "future_version"}) {
    EXPECT_EQ(fleet["rejected_by"][kind].get<int64_t>(), 3) << kind;
  }
  EXPECT_EQ(fleet["rejected_by"]["range"].get<int64_t>(), 12);
  // The injector's 200 perfect episodes (worker 900, whose every chunk was refused) stayed out
  // of the CSR/ISR window (nearly all arrive: the metrics topic keeps a history of 16); the
  // real actor's episodes are in it.
  const int64_t refused_episodes = fleet["refused_episodes"].get<int64_t>();
  EXPECT_GT(refused_episodes, 150);
  EXPECT_LE(refused_episodes, 200);
  EXPECT_GT(Json("summary.json")["episodes"].get<int64_t>(), 0);
  EXPECT_NE(learner.Output().find("episodes of worker 900 are not counted"), std::string::npos);
  // The extreme chunks poisoned nothing: the final weights are finite.
  const auto final_model =
      model::LoadCheckpoint<float>((dir_ / "learner" / "final.safetensors").string());
  for (float w : final_model.params()) ASSERT_TRUE(std::isfinite(w));
  // One log line at once, then at most one a second: far fewer lines than rejections.
  int lines = 0;
  std::istringstream out(learner.Output());
  for (std::string l; std::getline(out, l);) lines += l.find("rejected chunk") != std::string::npos;
  EXPECT_GE(lines, 1);
  EXPECT_LT(lines, 39);
}

}  // namespace
}  // namespace srmt

namespace srmt {
namespace {

// A second learner of the experiment on the domain, and a second actor with a worker id in
// use, refuse to start, naming the one already there; the fleet goes on training.
TEST_F(FleetTest, SecondLearnerAndDuplicateWorkerIdAreRefused) {
  ChildProcess& learner = Learner(1, {"--max-env-steps", "100000000", "--max-seconds", "120"});
  Actor(1, 0, "actor0");
  auto version = [&] { return Int(learner.Value("version")); };
  ASSERT_TRUE(Eventually([&] { return version() >= 1; }, seconds(60))) << learner.Output();
  ChildProcess& second = Learner(1, {"--max-seconds", "60"}, "learner2");
  EXPECT_EQ(second.Wait(seconds(60)), 1) << second.Output();
  EXPECT_NE(second.Output().find("another learner"), std::string::npos) << second.Output();
  ChildProcess& twin = Actor(1, 0, "actor0-twin");
  EXPECT_EQ(twin.Wait(seconds(60)), 1) << twin.Output();
  EXPECT_NE(twin.Output().find("as worker 0 of experiment"), std::string::npos) << twin.Output();
  const int64_t after = version();
  ASSERT_TRUE(Eventually([&] { return version() >= after + 1; }, seconds(60)))
      << "training stopped";
  learner.Terminate();
  EXPECT_EQ(learner.Wait(seconds(30)), 0) << learner.Output();
}

}  // namespace
}  // namespace srmt
