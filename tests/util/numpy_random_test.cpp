// numpy's generator and ours give the same streams for the calls POGEMA makes: every op of
// tests/tools/numpy_streams.py, run by Debian's python3-numpy, replayed on NumpyGenerator.
#include "common/util/numpy_random.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>
#include <vector>

namespace srmt::util {
namespace {

std::string RunNumpy(const std::string& args) {
  const std::string cmd = std::string(SRMT_NUMPY_PYTHON) + " " + SRMT_NUMPY_STREAMS + " " + args;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  if (!pipe) return {};
  std::string out;
  char buf[1 << 16];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe.get())) > 0) out.append(buf, n);
  return out;
}

TEST(NumpyRandom, SeedSequencePoolOfZeroMatchesNumpy) {
  // np.random.SeedSequence(0).pool and .generate_state(4) in numpy 1.24.
  const SeedSequence s(0);
  EXPECT_EQ(s.pool(), (std::array<uint32_t, 4>{4265667335u, 1328953910u, 1320288413u, 3365567143u}))
      << s.pool()[0] << " " << s.pool()[1] << " " << s.pool()[2] << " " << s.pool()[3];
}

TEST(NumpyRandom, StreamsEqualNumpyOverManySeedsAndBounds) {
  const std::string out = RunNumpy("--seeds 300");
  ASSERT_FALSE(out.empty()) << "could not run " << SRMT_NUMPY_PYTHON << " with numpy";
  size_t lines = 0, draws = 0, start = 0;
  while (start < out.size()) {
    size_t end = out.find('\n', start);
    if (end == std::string::npos) end = out.size();
    const auto line = nlohmann::json::parse(out.substr(start, end - start));
    start = end + 1;
    const uint64_t seed = line.at("seed").get<uint64_t>();
    NumpyGenerator rng(seed);
    for (const auto& op : line.at("ops")) {
      const std::string kind = op.at(0).get<std::string>();
      SCOPED_TRACE("seed " + std::to_string(seed) + " op " + op.dump().substr(0, 80));
      if (kind == "raw") {
        for (const auto& v : op.at(2)) ASSERT_EQ(rng.bits().NextUint64(), v.get<uint64_t>());
        draws += op.at(2).size();
      } else if (kind == "integers") {
        const int64_t low = op.at(1).get<int64_t>();
        const int64_t high = op.at(2).get<int64_t>();
        for (const auto& v : op.at(4)) ASSERT_EQ(rng.Integers(low, high), v.get<int64_t>());
        draws += op.at(4).size();
      } else if (kind == "shuffle") {
        std::vector<int> x(op.at(1).get<size_t>());
        std::iota(x.begin(), x.end(), 0);
        rng.Shuffle(x);
        ASSERT_EQ(x, op.at(2).get<std::vector<int>>());
        draws += x.size();
      } else if (kind == "choice") {
        const size_t pop = op.at(1).get<size_t>();
        for (const auto& v : op.at(3)) ASSERT_EQ(rng.ChoiceIndex(pop), v.get<size_t>());
        draws += op.at(3).size();
      } else {
        FAIL() << "unknown op " << kind;
      }
    }
    ++lines;
  }
  EXPECT_EQ(lines, 308u);
  EXPECT_GT(draws, 100000u);
}

TEST(NumpyRandom, IntegersRefusesAnEmptyRange) {
  NumpyGenerator rng(1);
  EXPECT_THROW(rng.Integers(3, 3), std::invalid_argument);
}

}  // namespace
}  // namespace srmt::util
