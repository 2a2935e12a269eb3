// Guards against the GCC 12.2 -march=native miscompile that the root CMakeLists works around.
#include <gtest/gtest.h>

#include <vector>

namespace {

// Not inlined into the test body so that the compiler sees the same pattern as in real code.
[[gnu::noinline]] std::vector<double> MixedInitializer() {
  std::vector<double> v = {1, 1, 1, 1, 1, 1, 0, 0};
  std::vector<double> w(6);
  v[0] += w[0];
  return v;
}

TEST(Compiler, VectorInitializerKeepsEveryValue) {
  const std::vector<double> v = MixedInitializer();
  ASSERT_EQ(v.size(), 8u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(v[i], 1.0) << i;
  EXPECT_EQ(v[6], 0.0);
  EXPECT_EQ(v[7], 0.0);
}

}  // namespace
