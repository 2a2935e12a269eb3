// The actor's weights reader over DDS refuses weights it must not run: another model config
// with the same parameter count (another head count), weights that are not finite, a wrong
// parameter count; it takes sound weights after them.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <thread>
#include <vector>

#include "actor/dds/dds_seam.hpp"
#include "common/model/model.hpp"
#include "common/transport/participant.hpp"
#include "common/transport/weights_channel.hpp"

namespace srmt {
namespace {

namespace tr = srmt::transport;
using std::chrono::milliseconds;

// A participant of its own on a domain of this test process (`slot` apart per test).
tr::ParticipantConfig TestParticipant(const char* name, int slot) {
  tr::ParticipantConfig pc;
  pc.profiles_file = std::string(SRMT_DDS_PROFILES_DIR) + "/local.xml";
  pc.domain_id = 100 + int((::getpid() + slot) % 120);
  pc.name = name;
  return pc;
}

// Publishes weights of experiment "ws-test" with `cfg` as their model config.
void Publish(tr::WeightsWriter& writer, int64_t version, const model::ModelConfig& cfg,
             std::vector<float> params) {
  tr::WeightsMessage m;
  m.experiment = "ws-test";
  m.version = version;
  m.model_config = cfg.ToJson();
  m.params = std::move(params);
  writer.Publish(m);
}

TEST(DdsWeightsSource, RefusesAnotherModelNonFiniteWeightsAndWrongCounts) {
  model::ModelConfig ours = model::Preset("bottleneck");
  model::ModelConfig other = ours;
  other.num_heads = ours.num_heads == 2 ? 4 : 2;  // same parameters, another attention
  const std::vector<float> params = model::SrmtModel<float>(ours).params();
  ASSERT_EQ(model::SrmtModel<float>(other).params().size(), params.size());

  tr::Participant participant(TestParticipant("weights-source-test", 0));
  tr::WeightsWriter writer(participant);
  actor::DdsWeightsSource source(participant, {.experiment = "ws-test",
                                               .num_params = int64_t(params.size()),
                                               .patience = milliseconds(0),
                                               .model_config = ours.ToJson()});
  ASSERT_TRUE(writer.WaitForReaders(1, std::chrono::seconds(20)));
  const auto publish = [&](int64_t version, const model::ModelConfig& cfg, std::vector<float> p) {
    Publish(writer, version, cfg, std::move(p));
    writer.WaitForAcknowledgments(std::chrono::seconds(10));
  };
  // Polls until the reader has seen `version` (accepted or refused).
  const auto settle = [&](int64_t refused, int64_t accepted_version) {
    for (int i = 0; i < 200; ++i) {
      const auto snap = source.Newest();
      const int64_t have = snap ? snap->version : -1;
      if (source.refused() >= refused && have == accepted_version) return true;
      std::this_thread::sleep_for(milliseconds(25));
    }
    return false;
  };
  publish(1, other, params);
  EXPECT_TRUE(settle(1, -1)) << "weights of another model config accepted";
  std::vector<float> nan = params;
  nan[7] = std::nanf("");
  publish(2, ours, nan);
  EXPECT_TRUE(settle(2, -1)) << "NaN weights accepted";
  publish(3, ours, std::vector<float>(params.size() + 1, 0.0f));
  EXPECT_TRUE(settle(3, -1)) << "a wrong parameter count accepted";
  publish(4, ours, params);
  EXPECT_TRUE(settle(3, 4)) << "sound weights refused";
  EXPECT_EQ(source.refused(), 3);
  EXPECT_EQ(source.Newest()->params, params);
}

// While the first weights do not come although a writer is matched (here: its only sample is
// refused), the source makes its reader anew, the wait doubling each time; weights published
// then arrive through the new reader.
TEST(DdsWeightsSource, MakesItsReaderAnewWhileTheFirstWeightsDoNotCome) {
  model::ModelConfig ours = model::Preset("bottleneck");
  model::ModelConfig other = ours;
  other.num_heads = ours.num_heads == 2 ? 4 : 2;
  const std::vector<float> params = model::SrmtModel<float>(ours).params();

  tr::Participant participant(TestParticipant("weights-rematch-test", 60));
  tr::WeightsWriter writer(participant);
  actor::DdsWeightsSource source(participant, {.experiment = "ws-test",
                                               .num_params = int64_t(params.size()),
                                               .patience = milliseconds(0),
                                               .model_config = ours.ToJson(),
                                               .first_weights_rematch = milliseconds(200)});
  ASSERT_TRUE(writer.WaitForReaders(1, std::chrono::seconds(20)));
  Publish(writer, 1, other, params);  // matched, but refused: no first weights
  std::atomic<bool> stop{false};
  std::future<std::shared_ptr<const rollout::WeightsSnapshot>> got =
      std::async(std::launch::async, [&] { return source.WaitNewer(-1, stop); });
  // 200 ms, then 400, 800, ...: by 2 s at least two re-matches and, doubling, at most four.
  const bool returned_early = got.wait_for(milliseconds(2000)) == std::future_status::ready;
  const int64_t rematches = source.rematches();
  EXPECT_FALSE(returned_early) << "WaitNewer returned without weights";
  EXPECT_GE(rematches, 2);
  EXPECT_LE(rematches, 4) << "the wait between re-matches does not grow";
  if (writer.WaitForReaders(1, std::chrono::seconds(20))) Publish(writer, 2, ours, params);
  if (got.wait_for(std::chrono::seconds(10)) != std::future_status::ready) stop.store(true);
  const std::shared_ptr<const rollout::WeightsSnapshot> snap = got.get();
  ASSERT_NE(snap, nullptr) << "weights published after a re-match did not arrive";
  EXPECT_EQ(snap->version, 2);
  EXPECT_EQ(snap->params, params);
}

}  // namespace
}  // namespace srmt
