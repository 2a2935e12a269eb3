// CRC-32C against published test vectors, and the fast path against the table.
#include "common/checkpoint/crc32c.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace srmt::checkpoint {
namespace {

TEST(Crc32c, KnownVectors) {
  // "123456789" is the standard check value; the 32-byte vectors are RFC 3720, B.4.
  const std::string check = "123456789";
  std::vector<uint8_t> zeros(32, 0x00), ones(32, 0xFF), ascending(32), descending(32);
  for (int i = 0; i < 32; ++i) {
    ascending[i] = static_cast<uint8_t>(i);
    descending[i] = static_cast<uint8_t>(31 - i);
  }
  for (auto* crc : {&Crc32c, &Crc32cPortable}) {
    EXPECT_EQ(crc(check.data(), check.size(), 0), 0xE3069283u);
    EXPECT_EQ(crc(zeros.data(), 32, 0), 0x8A9136AAu);
    EXPECT_EQ(crc(ones.data(), 32, 0), 0x62A8AB43u);
    EXPECT_EQ(crc(ascending.data(), 32, 0), 0x46DD794Eu);
    EXPECT_EQ(crc(descending.data(), 32, 0), 0x113FDB5Cu);
    EXPECT_EQ(crc(nullptr, 0, 0), 0u);
  }
}

TEST(Crc32c, FastPathMatchesTableAndExtends) {
  std::mt19937 rng(3);
  std::vector<uint8_t> data(1000);
  for (auto& b : data) b = static_cast<uint8_t>(rng());
  for (size_t offset : {0, 1, 3, 7}) {
    for (size_t n : {0, 1, 7, 8, 9, 63, 500, 993}) {
      EXPECT_EQ(Crc32c(data.data() + offset, n), Crc32cPortable(data.data() + offset, n))
          << offset << " " << n;
    }
  }
  for (size_t split : {0, 1, 13, 500, 1000}) {
    EXPECT_EQ(Crc32c(data.data() + split, 1000 - split, Crc32c(data.data(), split)),
              Crc32c(data.data(), 1000));
  }
  std::vector<uint8_t> flipped = data;
  flipped[500] ^= 0x01;
  EXPECT_NE(Crc32c(flipped.data(), 1000), Crc32c(data.data(), 1000));
}

}  // namespace
}  // namespace srmt::checkpoint
