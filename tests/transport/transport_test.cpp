// Transport integration tests: real peer processes over loopback/shared memory, one DDS
// domain per test process; unit tests of profile loading in process.
#include <fastrtps/attributes/PublisherAttributes.h>
#include <fastrtps/attributes/SubscriberAttributes.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <unistd.h>
#include <utime.h>

#include <array>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/transport/metrics_channel.hpp"
#include "common/transport/participant.hpp"
#include "common/transport/status_channel.hpp"
#include "common/transport/trajectory_channel.hpp"
#include "common/transport/weights_channel.hpp"
#include "tests/transport/child_process.hpp"

namespace srmt::transport {
namespace {

using srmt::testing::ChildProcess;
using std::chrono::milliseconds;

const std::string kPeer = SRMT_TRANSPORT_PEER;
// The one-host file with the zero-copy twins: these tests take both paths. local.xml, the
// default, is this file less its *_zero_copy profiles (LocalXmlIsTheZeroCopyFileLessItsTwins).
const std::string kLocalProfiles = std::string(SRMT_DDS_PROFILES_DIR) + "/local-zero-copy.xml";
const std::string kDefaultLocalProfiles = std::string(SRMT_DDS_PROFILES_DIR) + "/local.xml";
const std::string kMultiHostProfiles = std::string(SRMT_DDS_PROFILES_DIR) + "/multihost.xml";
const std::string kTestProfiles = SRMT_TRANSPORT_TEST_PROFILES;
constexpr int64_t kSixteenMegabytes = 4 * 1024 * 1024;  // floats
// Three zero-copy blocks (WEIGHTS_BLOCK_FLOATS = 4M floats each): a version in parts.
constexpr int64_t kThreeBlocks = 2 * 4 * 1024 * 1024 + 12345;  // floats

// A domain of this test process alone (gtest_discover_tests runs every test in its own
// process), so parallel ctest runs do not see each other.
int TestDomain() { return testing::TestDomain(0); }

// Fast DDS leaves a shared-memory port file (and its mutex) per port it listened on; a
// domain's ports are 7400 + 250 * domain + 0..249, and this domain is this process's alone.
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

// In-process tests: their participants are gone by TearDown.
class TransportProfiles : public ::testing::Test {
 protected:
  void TearDown() override { RemoveDomainShmFiles(TestDomain()); }
};

class TransportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("srmt_transport_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
    domain_ = std::to_string(TestDomain());
  }
  void TearDown() override {
    std::filesystem::remove_all(dir_);
    RemoveDomainShmFiles(TestDomain());
#ifdef SRMT_FASTDDS_TOOL
    // Removes shared-memory segments and port files left by peers that did not exit cleanly
    // (only zombies: files no live process holds).
    const std::string clean = std::string(SRMT_FASTDDS_TOOL) + " shm clean > /dev/null 2>&1";
    EXPECT_EQ(std::system(clean.c_str()), 0);
#endif
  }

  // A peer running `mode` with the common options and `args`.
  std::unique_ptr<ChildProcess> Peer(const std::string& name, const std::string& mode,
                                     std::vector<std::string> args) {
    std::vector<std::string> argv = {
        kPeer,        mode,           "--domain",         domain_,
        "--profiles", kLocalProfiles, "--extra-profiles", kTestProfiles};
    argv.insert(argv.end(), args.begin(), args.end());
    return std::make_unique<ChildProcess>(argv, (dir_ / (name + ".log")).string());
  }

  // Waits for `p` and expects exit status `expected`, printing its output otherwise.
  static void ExpectExit(ChildProcess& p, int expected, milliseconds timeout,
                         const std::string& what) {
    const auto status = p.Wait(timeout);
    ASSERT_TRUE(status.has_value()) << what << " did not finish in time:\n" << p.Output();
    EXPECT_EQ(*status, expected) << what << " output:\n" << p.Output();
  }

  std::filesystem::path dir_;
  std::string domain_;
};

TEST_F(TransportTest, SixteenMegabyteWeightsArriveByteExact) {
  auto reader = Peer("reader", "weights-reader",
                     {"--floats", std::to_string(kSixteenMegabytes), "--expect-version", "1",
                      "--timeout-ms", "30000"});
  auto writer = Peer("writer", "weights-writer",
                     {"--floats", std::to_string(kSixteenMegabytes), "--versions", "1",
                      "--wait-readers", "1", "--timeout-ms", "30000"});
  ExpectExit(*reader, 0, milliseconds(40000), "reader");
  ExpectExit(*writer, 0, milliseconds(40000), "writer");
  EXPECT_EQ(reader->Value("bytes_ok"), "1");
  EXPECT_EQ(reader->Value("first_version"), "1");
  std::cout << "16 MB weights, publish to checked: " << reader->Value("latency_ms") << " ms\n";
}

TEST_F(TransportTest, SuccessiveWeightsVersionsArriveByteExact) {
  // 6 versions 400 ms apart: the reader checks each one it sees (its receive buffers are
  // recycled between versions) and must end on the last.
  auto reader = Peer("reader", "weights-reader",
                     {"--floats", std::to_string(kSixteenMegabytes / 4), "--expect-version", "1",
                      "--follow-until", "6", "--timeout-ms", "20000"});
  auto writer = Peer("writer", "weights-writer",
                     {"--floats", std::to_string(kSixteenMegabytes / 4), "--versions", "6",
                      "--period-ms", "400", "--wait-readers", "1", "--timeout-ms", "20000"});
  ExpectExit(*reader, 0, milliseconds(40000), "reader");
  ExpectExit(*writer, 0, milliseconds(40000), "writer");
  EXPECT_EQ(reader->Value("last_version"), "6");
  EXPECT_EQ(reader->Value("bad"), "0");
  EXPECT_GE(std::stoll(reader->Value("followed")), 4) << reader->Output();
}

TEST_F(TransportTest, LateJoinerGetsOnlyTheNewestWeights) {
  auto writer =
      Peer("writer", "weights-writer",
           {"--floats", std::to_string(kThreeBlocks), "--versions", "5", "--hold-ms", "40000"});
  ASSERT_TRUE(writer->WaitForOutput("published_all=1", milliseconds(30000))) << writer->Output();
  // Started only after all five versions were published (with no reader to receive them). On
  // the zero-copy path (local-zero-copy.xml) a version is 3 blocks and the writer keeps 8: the late
  // reader sees version 4's last two and version 5 whole, and assembles only 5.
  auto reader = Peer("reader", "weights-reader",
                     {"--floats", std::to_string(kThreeBlocks), "--expect-version", "5",
                      "--linger-ms", "1000", "--timeout-ms", "20000"});
  ExpectExit(*reader, 0, milliseconds(30000), "late reader");
  EXPECT_EQ(reader->Value("first_version"), "5");
  EXPECT_EQ(reader->Value("accepted"), "1");
  EXPECT_EQ(reader->Value("bytes_ok"), "1");
  writer->Terminate();
  ExpectExit(*writer, 0, milliseconds(10000), "writer");
}

TEST_F(TransportTest, MalformedZeroCopyWeightsBlocksAreRefusedWithReasons) {
  // Six raw blocks each with one defect (layout version, part index, part size, unterminated
  // experiment, oversized config, wrong CRC), then a good version 7: each bad one is refused
  // and reported, and the good one arrives whole.
  auto reader = Peer(
      "reader", "weights-reader",
      {"--floats", "5000", "--expect-version", "7", "--linger-ms", "500", "--timeout-ms", "30000"});
  auto injector = Peer("injector", "weights-block-injector",
                       {"--floats", "5000", "--hold-ms", "3000", "--timeout-ms", "20000"});
  ExpectExit(*reader, 0, milliseconds(40000), "reader");
  EXPECT_EQ(reader->Value("refused"), "6") << reader->Output();
  EXPECT_EQ(reader->Value("bytes_ok"), "1");
  for (const char* reason : {"block type version 99", "inconsistent block (part 3 of 1",
                             "inconsistent block (part 0 of 1, 1001 of 1000", "name not terminated",
                             "config 1048576 bytes", "CRC-32C"}) {
    EXPECT_NE(reader->Output().find(reason), std::string::npos) << reason << "\n"
                                                                << reader->Output();
  }
  injector->Terminate();
  ExpectExit(*injector, 0, milliseconds(10000), "injector");
  EXPECT_EQ(injector->Value("injected"), "6") << injector->Output();
}

// The trajectory scenarios run on both paths: local-zero-copy.xml's profiles take the zero-copy one
// (they have *_zero_copy twins); test_profiles.xml's *_cdr profiles have none.
struct TrajectoryPath {
  std::string writer, reader, small_writer, small_reader, zero_copy;
};
const TrajectoryPath kZeroCopyPath{"srmt_trajectory_writer", "srmt_trajectory_reader",
                                   "test_trajectory_writer_small", "test_trajectory_reader_small",
                                   "1"};
const TrajectoryPath kCdrPath{"test_trajectory_writer_cdr", "test_trajectory_reader_cdr",
                              "test_trajectory_writer_small_cdr",
                              "test_trajectory_reader_small_cdr", "0"};

class TrajectoryTest : public TransportTest {
 protected:
  void StreamArrivesInOrderByteExact(const TrajectoryPath& path, const std::string& take_delay_ms) {
    auto reader = Peer("reader", "trajectory-reader",
                       {"--profile", path.reader, "--chunks", "120", "--timeout-ms", "20000",
                        "--take-delay-ms", take_delay_ms});
    ASSERT_TRUE(reader->WaitForOutput("reader_ready=1", milliseconds(10000))) << reader->Output();
    auto writer =
        Peer("writer", "trajectory-writer", {"--profile", path.writer, "--chunks", "120"});
    ExpectExit(*writer, 0, milliseconds(40000), "writer");
    ExpectExit(*reader, 0, milliseconds(40000), "reader");
    EXPECT_EQ(reader->Value("received"), "120");
    EXPECT_EQ(reader->Value("bad"), "0");
    EXPECT_EQ(reader->Value("missing"), "0");
    EXPECT_EQ(writer->Value("dropped"), "0");
    EXPECT_EQ(writer->Value("zero_copy"), path.zero_copy);
    EXPECT_EQ(reader->Value("zero_copy"), path.zero_copy);
  }

  void BackPressureBlocksTheWriter(const TrajectoryPath& path) {
    // Room for 2 chunks and a reader taking one chunk per 40 ms: the writer must wait.
    auto reader = Peer("reader", "trajectory-reader",
                       {"--profile", path.small_reader, "--chunks", "30", "--take-delay-ms", "40",
                        "--timeout-ms", "20000"});
    ASSERT_TRUE(reader->WaitForOutput("reader_ready=1", milliseconds(10000))) << reader->Output();
    auto writer =
        Peer("writer", "trajectory-writer",
             {"--profile", path.small_writer, "--chunks", "30", "--push-bound-ms", "20000"});
    ExpectExit(*writer, 0, milliseconds(40000), "writer");
    ExpectExit(*reader, 0, milliseconds(40000), "reader");
    EXPECT_EQ(writer->Value("zero_copy"), path.zero_copy);
    EXPECT_EQ(writer->Value("sent"), "30");
    EXPECT_EQ(writer->Value("dropped"), "0");
    EXPECT_GT(std::stoll(writer->Value("retries")), 0) << writer->Output();
    EXPECT_GE(std::stod(writer->Value("max_push_ms")), 40.0) << writer->Output();
    EXPECT_EQ(reader->Value("received"), "30");
    EXPECT_EQ(reader->Value("missing"), "0");
    EXPECT_EQ(reader->Value("sample_lost"), "0");
  }

  void ChunksGivenUpOnAreCounted(const TrajectoryPath& path) {
    // The reader takes 3 chunks and then stops taking: with room for 2 chunks and a 300 ms
    // push bound the writer must give up on some chunks, and say so.
    auto reader = Peer("reader", "trajectory-reader",
                       {"--profile", path.small_reader, "--chunks", "12", "--stop-after", "3",
                        "--hold-ms", "8000", "--timeout-ms", "20000"});
    ASSERT_TRUE(reader->WaitForOutput("reader_ready=1", milliseconds(10000))) << reader->Output();
    auto writer = Peer("writer", "trajectory-writer",
                       {"--profile", path.small_writer, "--chunks", "12", "--push-bound-ms", "300",
                        "--ack-timeout-ms", "500", "--allow-drops"});
    ExpectExit(*writer, 0, milliseconds(30000), "writer");
    EXPECT_EQ(writer->Value("zero_copy"), path.zero_copy);
    const int64_t sent = std::stoll(writer->Value("sent"));
    const int64_t dropped = std::stoll(writer->Value("dropped"));
    EXPECT_GT(dropped, 0) << writer->Output();
    EXPECT_EQ(sent + dropped, 12);
    EXPECT_EQ(writer->Value("failed"), writer->Value("dropped"));
    EXPECT_EQ(writer->Value("chunk_dropped_events"), writer->Value("dropped"));
    EXPECT_NE(writer->Output().find("chunk_dropped"), std::string::npos) << "no warning logged";
    reader->Terminate();
    ExpectExit(*reader, 0, milliseconds(10000), "reader");
    EXPECT_EQ(reader->Value("received"), "3");
  }
};

TEST_F(TrajectoryTest, ChunkStreamArrivesInOrderByteExact) {
  StreamArrivesInOrderByteExact(kZeroCopyPath, "0");
}
TEST_F(TrajectoryTest, CdrChunkStreamArrivesInOrderByteExact) {
  StreamArrivesInOrderByteExact(kCdrPath, "0");
}
// The writer finishes (and exits) long before the slow reader has taken its last chunks: on
// the zero-copy path they were copied out of the writer's shared memory as they came.
TEST_F(TrajectoryTest, ChunksOfAWriterThatExitedAreStillTakenWhole) {
  StreamArrivesInOrderByteExact(kZeroCopyPath, "25");
}
TEST_F(TrajectoryTest, BackPressureBlocksTheWriterInsteadOfLosingChunks) {
  BackPressureBlocksTheWriter(kZeroCopyPath);
}
TEST_F(TrajectoryTest, CdrBackPressureBlocksTheWriterInsteadOfLosingChunks) {
  BackPressureBlocksTheWriter(kCdrPath);
}
TEST_F(TrajectoryTest, ChunksGivenUpOnAreCountedAndReported) {
  ChunksGivenUpOnAreCounted(kZeroCopyPath);
}
TEST_F(TrajectoryTest, CdrChunksGivenUpOnAreCountedAndReported) {
  ChunksGivenUpOnAreCounted(kCdrPath);
}

TEST_F(TrajectoryTest, MalformedZeroCopyBlocksAreRefusedWithReasons) {
  auto reader = Peer("reader", "trajectory-reader", {"--chunks", "2", "--timeout-ms", "20000"});
  ASSERT_TRUE(reader->WaitForOutput("reader_ready=1", milliseconds(10000))) << reader->Output();
  auto injector = Peer("injector", "trajectory-block-injector", {"--hold-ms", "1000"});
  ExpectExit(*reader, 0, milliseconds(30000), "reader");
  ExpectExit(*injector, 0, milliseconds(30000), "injector");
  EXPECT_EQ(injector->Value("injected"), "7") << injector->Output();
  // The two good chunks (one after all seven defects) arrive whole; each defect is refused and
  // named.
  EXPECT_EQ(reader->Value("received"), "2");
  EXPECT_EQ(reader->Value("bad"), "0");
  EXPECT_EQ(reader->Value("zero_copy"), "1");
  EXPECT_EQ(reader->Value("refused"), "7") << reader->Output();
  for (const char* reason :
       {"block type version 99", "part 3 of 1", "inconsistent (part 0 of 1",
        "2147483648-byte chunk", "not an encoded chunk", "out of order", "never came"}) {
    EXPECT_NE(reader->Output().find(reason), std::string::npos) << reason << "\n"
                                                                << reader->Output();
  }
}

TEST_F(TrajectoryTest, AWriterKilledMidStreamLeavesTheReaderWhole) {
  // The reader takes slowly, so chunks wait in its queue when the writer is SIGKILLed: what
  // arrived is whole and in order, the reader neither crashes nor hangs. On the CDR path, the
  // default's (local.xml): a data-sharing reader can abort when its writer dies holding the
  // reader's notification mutex (Fast DDS 2.9.1; docs/transport.md#a-killed-peer).
  auto reader = Peer("reader", "trajectory-reader",
                     {"--profile", kCdrPath.reader, "--chunks", "1000", "--take-delay-ms", "5",
                      "--timeout-ms", "8000"});
  ASSERT_TRUE(reader->WaitForOutput("reader_ready=1", milliseconds(10000))) << reader->Output();
  auto writer = Peer("writer", "trajectory-writer",
                     {"--profile", kCdrPath.writer, "--chunks", "1000", "--progress-every", "20"});
  ASSERT_TRUE(writer->WaitForOutput("pushed=40", milliseconds(20000))) << writer->Output();
  writer->Kill();
  ExpectExit(*reader, 1, milliseconds(30000), "reader");  // 1: fewer than 1000, as it should
  const int64_t received = std::stoll(reader->Value("received"));
  EXPECT_GT(received, 0) << reader->Output();
  EXPECT_LT(received, 1000);
  EXPECT_EQ(reader->Value("bad"), "0");
  EXPECT_EQ(reader->Value("out_of_order"), "0");
  EXPECT_EQ(reader->Value("missing"), "0");
  EXPECT_EQ(reader->Value("zero_copy"), "0");
}

TEST_F(TransportTest, IncompatibleDeadlineIsReported) {
  // The reader asks for a 10 ms deadline the weights writer does not offer. Fast DDS 2.9
  // reports it on the reader's side every time; the writer's on_offered_incompatible_qos
  // fires only in some discovery orders, so the writer's count is printed, not required.
  auto writer = Peer("writer", "weights-writer",
                     {"--floats", "1024", "--versions", "1", "--hold-ms", "30000"});
  auto reader = Peer("reader", "weights-reader",
                     {"--profile", "test_weights_reader_deadline_10ms", "--floats", "1024",
                      "--expect-incompatible", "--timeout-ms", "20000"});
  ExpectExit(*reader, 0, milliseconds(30000), "reader");
  EXPECT_GE(std::stoll(reader->Value("requested_incompatible_qos")), 1);
  EXPECT_EQ(reader->Value("accepted"), "0");
  EXPECT_NE(reader->Output().find("requested_incompatible_qos on srmt/weights"), std::string::npos)
      << "no warning logged:\n"
      << reader->Output();
  EXPECT_NE(reader->Output().find("incompatible deadline"), std::string::npos) << reader->Output();
  writer->Terminate();
  ExpectExit(*writer, 0, milliseconds(10000), "writer");
  std::cout << "writer side: offered_incompatible_qos=" << writer->Value("offered_incompatible_qos")
            << "\n";
}

TEST_F(TransportTest, BestEffortWeightsWriterIsReportedByTheReader) {
  // A BEST_EFFORT, VOLATILE writer cannot serve the RELIABLE, TRANSIENT_LOCAL weights reader.
  auto writer = Peer("writer", "weights-writer",
                     {"--profile", "test_weights_writer_best_effort_volatile", "--floats", "1024",
                      "--versions", "1", "--hold-ms", "30000"});
  auto reader = Peer("reader", "weights-reader",
                     {"--floats", "1024", "--expect-incompatible", "--timeout-ms", "20000"});
  ExpectExit(*reader, 0, milliseconds(30000), "reader");
  EXPECT_GE(std::stoll(reader->Value("requested_incompatible_qos")), 1);
  EXPECT_EQ(reader->Value("accepted"), "0");
  EXPECT_NE(reader->Output().find("incompatible reliability"), std::string::npos)
      << reader->Output();
  writer->Terminate();
  ExpectExit(*writer, 0, milliseconds(10000), "writer");
}

#ifdef SRMT_DISCOVERY_SERVER
TEST_F(TransportTest, MultiHostProfileWorksThroughADiscoveryServer) {
  // multihost.xml with the server's port made unique to this test process.
  const std::string port = std::to_string(20000 + getpid() % 20000);
  std::ifstream in(kMultiHostProfiles);
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  const std::string standard = "<port>11811</port>";
  ASSERT_NE(xml.find(standard), std::string::npos);
  xml.replace(xml.find(standard), standard.size(), "<port>" + port + "</port>");
  const std::string profiles = (dir_ / "multihost.xml").string();
  std::ofstream(profiles) << xml;

  ChildProcess server({SRMT_DISCOVERY_SERVER, "-i", "0", "-l", "127.0.0.1", "-p", port},
                      (dir_ / "server.log").string());
  auto peer = [&](const std::string& name, std::vector<std::string> args) {
    std::vector<std::string> argv = {kPeer, args[0], "--domain", domain_, "--profiles", profiles};
    argv.insert(argv.end(), args.begin() + 1, args.end());
    return std::make_unique<ChildProcess>(argv, (dir_ / (name + ".log")).string());
  };
  auto reader = peer("reader", {"weights-reader", "--floats", std::to_string(kSixteenMegabytes),
                                "--expect-version", "1", "--timeout-ms", "30000"});
  auto writer = peer("writer", {"weights-writer", "--floats", std::to_string(kSixteenMegabytes),
                                "--versions", "1", "--wait-readers", "1", "--timeout-ms", "30000"});
  ExpectExit(*reader, 0, milliseconds(40000), "reader");
  ExpectExit(*writer, 0, milliseconds(40000), "writer");
  EXPECT_EQ(reader->Value("bytes_ok"), "1");
  std::cout << "16 MB weights over UDP via the discovery server: " << reader->Value("latency_ms")
            << " ms\n";
  server.Terminate();
  server.Wait(milliseconds(5000));
}
#endif

TEST_F(TransportTest, KilledProcessIsNoticedByItsLivelinessLease) {
  auto reader = Peer("reader", "status-reader", {"--timeout-ms", "15000"});
  ASSERT_TRUE(reader->WaitForOutput("reader_ready=1", milliseconds(10000))) << reader->Output();
  auto writer = Peer("writer", "status-writer", {"--period-ms", "200", "--beats", "1000"});
  ASSERT_TRUE(reader->WaitForOutput("alive=1", milliseconds(15000))) << reader->Output();
  EXPECT_EQ(reader->Value("state"), "running");
  EXPECT_EQ(reader->Value("role"), "actor");
  EXPECT_EQ(reader->Value("counters"), "2");
  EXPECT_NE(reader->Output().find("metric=env_steps_per_s="), std::string::npos);
  writer->Kill();  // no goodbye: only the 3 s lease can tell
  ExpectExit(*reader, 0, milliseconds(20000), "reader");
  EXPECT_EQ(reader->Value("not_alive_reported"), "1");
  EXPECT_LT(std::stod(reader->Value("waited_ms")), 10000.0);
}

TEST_F(TransportProfiles, LocalProfilesCreateEveryChannelAndASecondDeploymentFileThrows) {
  ParticipantConfig config;
  config.profiles_file = kLocalProfiles;
  config.domain_id = TestDomain();
  Participant participant(config);
  WeightsWriter weights_writer(participant);
  WeightsReader weights_reader(participant);
  TrajectoryWriter trajectory_writer(participant);
  TrajectoryReader trajectory_reader(participant);
  StatusWriter status_writer(participant);
  StatusReader status_reader(participant);
  MetricsWriter metrics_writer(participant);
  MetricsReader metrics_reader(participant);
  EXPECT_EQ(weights_reader.Newest(), nullptr);
  // The same process cannot switch to another deployment file (the multi-host profile is
  // exercised in its own processes by MultiHostProfileWorksThroughADiscoveryServer).
  config.profiles_file = kMultiHostProfiles;
  EXPECT_THROW(Participant{config}, std::runtime_error);
}

// local.xml, the default, is local-zero-copy.xml less its *_zero_copy profiles: the same
// profiles otherwise (comments and layout aside), so the two cannot drift apart.
TEST(TransportFiles, LocalXmlIsTheZeroCopyFileLessItsTwins) {
  const auto read = [](const std::string& file) {
    std::ifstream in(file);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  };
  const auto normalised = [](std::string text) {
    static const std::regex comment(R"(<!--[\s\S]*?-->)");
    static const std::regex twin(
        R"(<(data_writer|data_reader) profile_name="[A-Za-z0-9_]*_zero_copy">[\s\S]*?</\1>)");
    static const std::regex space(R"(\s+)");
    text = std::regex_replace(text, comment, "");
    text = std::regex_replace(text, twin, "");
    return std::regex_replace(text, space, " ");
  };
  const std::string plain = read(kDefaultLocalProfiles);
  const std::string zero_copy = read(kLocalProfiles);
  ASSERT_FALSE(plain.empty());
  EXPECT_EQ(plain.find("_zero_copy\""), std::string::npos) << "local.xml has a zero-copy twin";
  EXPECT_NE(zero_copy.find("srmt_trajectory_writer_zero_copy\""), std::string::npos);
  EXPECT_NE(zero_copy.find("srmt_weights_writer_zero_copy\""), std::string::npos);
  EXPECT_EQ(normalised(plain), normalised(zero_copy));
}

// The default one-host file takes the CDR path on every channel.
TEST_F(TransportProfiles, DefaultLocalProfilesTakeTheCdrPath) {
  ParticipantConfig config;
  config.profiles_file = kDefaultLocalProfiles;
  config.domain_id = TestDomain();
  Participant participant(config);
  EXPECT_FALSE(WeightsWriter(participant).zero_copy());
  EXPECT_FALSE(WeightsReader(participant).zero_copy());
  EXPECT_FALSE(TrajectoryWriter(participant).zero_copy());
  EXPECT_FALSE(TrajectoryReader(participant).zero_copy());
  EXPECT_FALSE(
      TrajectoryWriter(participant, {.profile = "srmt_trajectory_writer_small"}).zero_copy());
}

// Each version that becomes the newest is reported once, with the writer's publish time and
// the arrival time (system_clock): how tests/multihost/netns_scale.sh times a version's way to
// every actor.
TEST_F(TransportProfiles, EachNewestWeightsVersionReportsItsPublishAndArrivalTimes) {
  ParticipantConfig config;
  config.profiles_file = kDefaultLocalProfiles;
  config.domain_id = TestDomain();
  Participant participant(config);
  std::mutex mu;
  std::vector<std::array<int64_t, 3>> arrivals;
  WeightsReaderOptions ro;
  ro.on_newest = [&](int64_t version, int64_t published_ns, int64_t arrived_ns) {
    std::lock_guard lock(mu);
    arrivals.push_back({version, published_ns, arrived_ns});
  };
  WeightsReader reader(participant, ro);
  WeightsWriter writer(participant);
  ASSERT_TRUE(writer.WaitForReaders(1, std::chrono::seconds(10)));
  const int64_t before_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                std::chrono::system_clock::now().time_since_epoch())
                                .count();
  for (int64_t v = 1; v <= 3; ++v) {
    WeightsMessage w;
    w.version = v;
    w.params.assign(1000, float(v));
    writer.Publish(w);
    ASSERT_NE(reader.WaitNewer(v - 1, std::chrono::seconds(10)), nullptr);
    ASSERT_EQ(reader.Newest()->version, v);
  }
  // The listener reports after it made the version the newest: wait for the third report.
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < until) {
    {
      std::lock_guard lock(mu);
      if (arrivals.size() >= 3) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::lock_guard lock(mu);
  ASSERT_EQ(arrivals.size(), 3u);
  for (size_t i = 0; i < arrivals.size(); ++i) {
    const auto [version, published_ns, arrived_ns] = arrivals[i];
    EXPECT_EQ(version, int64_t(i) + 1);
    EXPECT_GE(published_ns, before_ns);
    EXPECT_GE(arrived_ns, published_ns);
    EXPECT_LT(arrived_ns - published_ns, int64_t(10e9));
  }
}

// An actor's relay participant (loopback UDP, the host profile of multihost.xml, domain + 1)
// beside its fleet participant in one process: both come up from the one profiles file, and
// the relay topic carries the weights with the learner's publish time.
TEST_F(TransportProfiles, RelayParticipantBesideTheFleetParticipantPassesWeightsOn) {
  ParticipantConfig fleet;
  fleet.profiles_file = kMultiHostProfiles;
  fleet.domain_id = TestDomain();
  Participant fleet_participant(fleet);
  ParticipantConfig host = fleet;
  host.participant_profile = kHostParticipantProfile;
  host.domain_id = (TestDomain() + 1) % 233;
  {
    Participant host_participant(host);
    WeightsWriter writer(host_participant,
                         {.topic = kRelayWeightsTopic, .keep_publish_time = true});
    WeightsReader reader(host_participant, {.topic = kRelayWeightsTopic});
    ASSERT_TRUE(writer.WaitForReaders(1, std::chrono::seconds(10)));
    WeightsMessage w;
    w.version = 7;
    w.publish_time_ns = 123456789;
    w.params.assign(5000, 0.5f);
    writer.Publish(w);
    const auto got = reader.WaitNewer(-1, std::chrono::seconds(10));
    ASSERT_NE(got, nullptr);
    EXPECT_EQ(got->version, 7);
    EXPECT_EQ(got->publish_time_ns, 123456789);
    EXPECT_EQ(got->params, w.params);
  }
  RemoveDomainShmFiles(host.domain_id);
}

TEST_F(TransportProfiles, MissingFileOrProfileThrows) {
  ParticipantConfig config;
  config.domain_id = TestDomain();
  config.profiles_file = kLocalProfiles + ".missing";
  EXPECT_THROW(Participant{config}, std::runtime_error);
  config.profiles_file = kLocalProfiles;
  config.participant_profile = "no_such_profile";
  EXPECT_THROW(Participant{config}, std::runtime_error);
  config.participant_profile = kParticipantProfile;
  Participant participant(config);
  EXPECT_THROW(WeightsWriter(participant, {.profile = "no_such_writer_profile"}),
               std::runtime_error);
}

// The pool rule of deploy/profiles/local-zero-copy.xml (Fast DDS 2.9.1's data-sharing readers
// acknowledge a block on arrival, not when taken): each zero-copy writer's pool must hold its
// history, every block its reader can hold unread, and a loan; otherwise a writer reuses blocks a
// reader has not read (seen with zero-copy trajectory blocks: torn and lost chunks).
TEST_F(TransportProfiles, ZeroCopyWritersPoolHoldsItsReadersUnreadBlocks) {
  namespace xml = eprosima::fastrtps::xmlparser;
  namespace rtps = eprosima::fastrtps::rtps;
  for (const std::string& file : {kLocalProfiles, kTestProfiles}) {
    ASSERT_EQ(xml::XMLProfileManager::loadXMLFile(file), xml::XMLP_ret::XML_OK) << file;
  }
  const std::vector<std::pair<std::string, std::string>> pairs = {
      {"srmt_weights_writer_zero_copy", "srmt_weights_reader_zero_copy"}};
  for (const auto& [writer, reader] : pairs) {
    eprosima::fastrtps::PublisherAttributes w;
    eprosima::fastrtps::SubscriberAttributes r;
    ASSERT_EQ(xml::XMLProfileManager::fillPublisherAttributes(writer, w, false),
              xml::XMLP_ret::XML_OK)
        << writer;
    ASSERT_EQ(xml::XMLProfileManager::fillSubscriberAttributes(reader, r, false),
              xml::XMLP_ret::XML_OK)
        << reader;
    const auto held = [](const eprosima::fastrtps::TopicAttributes& t) {
      return t.historyQos.kind == eprosima::fastrtps::KEEP_LAST_HISTORY_QOS
                 ? t.historyQos.depth
                 : t.resourceLimitsQos.max_samples;
    };
    const int32_t pool =
        w.topic.resourceLimitsQos.max_samples + w.topic.resourceLimitsQos.extra_samples;
    EXPECT_GE(pool, held(w.topic) + held(r.topic) + 1)
        << writer << " (pool " << pool << ") with " << reader << " (" << held(r.topic)
        << " unread)";
    EXPECT_EQ(w.historyMemoryPolicy, rtps::PREALLOCATED_MEMORY_MODE)
        << writer << ": data-sharing needs a preallocated writer history";
  }
  // Trajectory writers: the window of one-block chunks a reader may hold untaken, by the pool
  // rule of common/transport/trajectory_blocks.cpp (pool = 2 x history + 2 + window), is the
  // one each profile's comment promises (and the CDR writer of the same name had in flight).
  const std::vector<std::pair<std::string, int32_t>> windows = {
      {"srmt_trajectory_writer_zero_copy", 8},
      {"srmt_trajectory_writer_small_zero_copy", 64},
      {"test_trajectory_writer_small_zero_copy", 2}};
  for (const auto& [writer, window] : windows) {
    eprosima::fastrtps::PublisherAttributes w;
    ASSERT_EQ(xml::XMLProfileManager::fillPublisherAttributes(writer, w, false),
              xml::XMLP_ret::XML_OK)
        << writer;
    const auto& limits = w.topic.resourceLimitsQos;
    EXPECT_EQ(limits.max_samples + limits.extra_samples - 2 * limits.max_samples - 2, window)
        << writer;
    EXPECT_EQ(w.historyMemoryPolicy, rtps::PREALLOCATED_MEMORY_MODE) << writer;
    EXPECT_EQ(w.qos.m_durability.kind, eprosima::fastrtps::VOLATILE_DURABILITY_QOS) << writer;
  }
}

}  // namespace
}  // namespace srmt::transport

TEST(TransportFiles, OnlyOldUnmappedDataSharingPoolsOfThisUserAreRemoved) {
  namespace fs = std::filesystem;
  const std::string tag = std::to_string(getpid());
  const fs::path old_unmapped = "/dev/shm/fast_datasharing_srmttest_" + tag + "_old";
  const fs::path old_mapped = "/dev/shm/fast_datasharing_srmttest_" + tag + "_mapped";
  const fs::path fresh = "/dev/shm/fast_datasharing_srmttest_" + tag + "_fresh";
  for (const auto& f : {old_unmapped, old_mapped, fresh})
    std::ofstream(f) << std::string(4096, 'x');
  const utimbuf hour_ago{time(nullptr) - 3600, time(nullptr) - 3600};
  ASSERT_EQ(utime(old_unmapped.c_str(), &hour_ago), 0);
  ASSERT_EQ(utime(old_mapped.c_str(), &hour_ago), 0);
  const int fd = open(old_mapped.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  void* map = mmap(nullptr, 4096, PROT_READ, MAP_SHARED, fd, 0);
  ASSERT_NE(map, MAP_FAILED);
  const auto removed = srmt::transport::RemoveStaleSharedMemoryFiles(10.0);
  munmap(map, 4096);
  close(fd);
  EXPECT_NE(std::find(removed.begin(), removed.end(), old_unmapped.filename().string()),
            removed.end());
  EXPECT_FALSE(fs::exists(old_unmapped));
  EXPECT_TRUE(fs::exists(old_mapped)) << "a file some process maps is in use";
  EXPECT_TRUE(fs::exists(fresh)) << "a file younger than min_age_s may be about to be mapped";
  fs::remove(old_mapped);
  fs::remove(fresh);
}

// The files a SIGKILLed process leaves (its 128 MiB transport segment, its ports, their lock
// files and mutexes), whole or damaged (0 bytes, zero-filled, garbage), are removed group by
// group once old; a group any file of which a live process maps, or whose lock file is held,
// stays whole, as does a group with a young file (about to be mapped), and so do other files.
TEST(TransportFiles, StaleTransportSegmentsAndPortsAreRemovedGroupByGroup) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("srmt_stale_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto make = [&](const std::string& name, const std::string& bytes, bool old = true) {
    std::ofstream(dir / name) << bytes;
    const utimbuf hour_ago{time(nullptr) - 3600, time(nullptr) - 3600};
    if (old) utime((dir / name).c_str(), &hour_ago);
  };
  const std::string garbage = "\x13\x99garbage-not-a-semaphore-32-byt";
  // Dead: a segment with its lock, a port with a damaged mutex, a 0-byte port, a zeroed one.
  make("fastrtps_0123456789abcdef", std::string(8192, 'x'));
  make("fastrtps_0123456789abcdef_el", "");
  make("fastrtps_port7410", std::string(4096, 'x'));
  make("fastrtps_port7410_el", "");
  make("sem.fastrtps_port7410_mutex", garbage);
  make("fastrtps_port7411", "");
  make("sem.fastrtps_port7411_mutex", "");
  make("fastrtps_port7412", std::string(4096, '\0'));
  // Live: a segment a process maps (its lock file is not mapped), a port whose lock is held.
  make("fastrtps_fedcba9876543210", std::string(4096, 'x'));
  make("fastrtps_fedcba9876543210_el", "");
  make("fastrtps_port7414", std::string(4096, 'x'));
  make("fastrtps_port7414_el", "");
  make("sem.fastrtps_port7414_mutex", garbage);
  // Young: a port whose mutex was just made. Not Fast DDS's: kept whatever its age.
  make("fastrtps_port7416", std::string(4096, 'x'));
  make("sem.fastrtps_port7416_mutex", garbage, /*old=*/false);
  make("srmt_participant_d0_id0.lock", "");
  make("other_program_segment", "x");
  // Dead, but its participant id (domain 0, id 4) reserved by a live process, which is making
  // its port files afresh under these names: kept.
  make("fastrtps_port7418", std::string(4096, 'x'));
  make("sem.fastrtps_port7418_mutex", garbage);
  const int reserved_fd =
      open((dir / "srmt_participant_d0_id4.lock").c_str(), O_RDWR | O_CREAT, 0600);
  ASSERT_GE(reserved_fd, 0);
  ASSERT_EQ(flock(reserved_fd, LOCK_EX | LOCK_NB), 0);
  const int mapped_fd = open((dir / "fastrtps_fedcba9876543210").c_str(), O_RDONLY);
  ASSERT_GE(mapped_fd, 0);
  void* map = mmap(nullptr, 4096, PROT_READ, MAP_SHARED, mapped_fd, 0);
  ASSERT_NE(map, MAP_FAILED);
  const int lock_fd = open((dir / "fastrtps_port7414_el").c_str(), O_RDONLY);
  ASSERT_GE(lock_fd, 0);
  ASSERT_EQ(flock(lock_fd, LOCK_EX | LOCK_NB), 0);
  uint64_t bytes = 0;
  const auto removed = srmt::transport::RemoveStaleSharedMemoryFiles(10.0, dir.string(), &bytes);
  munmap(map, 4096);
  close(mapped_fd);
  close(lock_fd);
  close(reserved_fd);
  EXPECT_EQ(removed.size(), 8u);
  EXPECT_EQ(bytes, 8192u + 4096u + 4096u + garbage.size());
  for (const char* gone :
       {"fastrtps_0123456789abcdef", "fastrtps_0123456789abcdef_el", "fastrtps_port7410",
        "fastrtps_port7410_el", "sem.fastrtps_port7410_mutex", "fastrtps_port7411",
        "sem.fastrtps_port7411_mutex", "fastrtps_port7412"}) {
    EXPECT_FALSE(fs::exists(dir / gone)) << gone;
  }
  for (const char* kept :
       {"fastrtps_fedcba9876543210", "fastrtps_fedcba9876543210_el", "fastrtps_port7414",
        "fastrtps_port7414_el", "sem.fastrtps_port7414_mutex", "fastrtps_port7416",
        "sem.fastrtps_port7416_mutex", "srmt_participant_d0_id0.lock", "other_program_segment"}) {
    EXPECT_TRUE(fs::exists(dir / kept)) << kept;
  }
  fs::remove_all(dir);
}

// A participant id is fresh when no live process maps or locks its two ports' files and no
// other reservation holds it: a port a process still maps is skipped (a dead owner's port
// another process maps can stay deaf), the files of a port nobody uses any more are removed
// and the id taken; processes starting at once get different ids.
TEST(TransportFiles, FreshParticipantIdSkipsPortsInUseAndTakesDeadOnes) {
  namespace fs = std::filesystem;
  using srmt::transport::ReserveSharedMemoryParticipantId;
  const fs::path dir = fs::temp_directory_path() / ("srmt_ports_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int domain = 3;
  const auto port_file = [&](int id, int which, const std::string& suffix = "") {
    return dir / ("fastrtps_port" + std::to_string(7410 + 250 * domain + 2 * id + which) + suffix);
  };
  {
    const auto first = ReserveSharedMemoryParticipantId(domain, dir.string());
    EXPECT_EQ(first.id(), 0);
    const auto second = ReserveSharedMemoryParticipantId(domain, dir.string());
    EXPECT_EQ(second.id(), 1) << "an id reserved by a process starting now is skipped";
  }
  // id 0: its user port is mapped (a live participant, or a sender still holding a dead one's);
  // id 1: its metatraffic port's lock is held (a live listener); id 2: a dead process's files.
  for (int id : {0, 1, 2}) {
    for (int which : {0, 1}) {
      std::ofstream(port_file(id, which)) << std::string(4096, 'x');
      std::ofstream(port_file(id, which, "_el"));
    }
  }
  const int mapped_fd = open(port_file(0, 1).c_str(), O_RDONLY);
  ASSERT_GE(mapped_fd, 0);
  void* map = mmap(nullptr, 4096, PROT_READ, MAP_SHARED, mapped_fd, 0);
  ASSERT_NE(map, MAP_FAILED);
  const int lock_fd = open(port_file(1, 0, "_el").c_str(), O_RDONLY);
  ASSERT_GE(lock_fd, 0);
  ASSERT_EQ(flock(lock_fd, LOCK_EX | LOCK_NB), 0);
  {
    const auto r = ReserveSharedMemoryParticipantId(domain, dir.string());
    EXPECT_EQ(r.id(), 2);
  }
  EXPECT_TRUE(fs::exists(port_file(0, 0))) << "a port whose twin is mapped stays";
  EXPECT_TRUE(fs::exists(port_file(1, 1)));
  EXPECT_FALSE(fs::exists(port_file(2, 0))) << "a dead process's port is removed";
  EXPECT_FALSE(fs::exists(port_file(2, 1, "_el")));
  munmap(map, 4096);
  close(mapped_fd);
  close(lock_fd);
  // Nothing holds ids 0 and 1 any more: the lowest is taken.
  EXPECT_EQ(ReserveSharedMemoryParticipantId(domain, dir.string()).id(), 0);
  fs::remove_all(dir);
}
