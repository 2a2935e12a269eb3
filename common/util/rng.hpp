// Fixed, portable pseudo-random numbers (splitmix64 seeding, xoshiro256**) for maps, tasks,
// episodes and action sampling, so a seed gives the same result on every run and host:
// std:: distributions are implementation-defined and are never used.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>

namespace srmt::util {

// One splitmix64 step: used to expand a seed and to derive child seeds from (seed, index).
inline uint64_t SplitMix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A child seed for stream `index` of `seed` (per-env, per-agent generators).
inline uint64_t DeriveSeed(uint64_t seed, uint64_t index) {
  uint64_t s = seed ^ (0xD1B54A32D192ED03ull * (index + 1));
  SplitMix64(s);
  return SplitMix64(s);
}

// xoshiro256** 1.0 (Blackman & Vigna), state filled from splitmix64.
class Rng {
 public:
  explicit Rng(uint64_t seed = 0) { Seed(seed); }

  void Seed(uint64_t seed) {
    uint64_t sm = seed;
    for (uint64_t& w : s_) w = SplitMix64(sm);
  }

  uint64_t Next() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  // Uniform integer in [0, n) for n > 0, by rejection so that no value is favoured.
  uint64_t Below(uint64_t n) {
    const uint64_t limit = ~uint64_t{0} - (~uint64_t{0} % n);
    uint64_t x;
    do {
      x = Next();
    } while (x >= limit);
    return x % n;
  }

  // Uniform integer in [lo, hi], both inclusive.
  int64_t Between(int64_t lo, int64_t hi) { return lo + int64_t(Below(uint64_t(hi - lo) + 1)); }

  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return double(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

  bool Bernoulli(double p) { return Uniform() < p; }

  // The four state words, for checkpoints: set_state(state()) continues the same stream.
  std::array<uint64_t, 4> state() const { return {s_[0], s_[1], s_[2], s_[3]}; }
  // Throws std::invalid_argument on the all-zero state (xoshiro's one fixed point, which no
  // seed produces).
  void set_state(const std::array<uint64_t, 4>& state) {
    if ((state[0] | state[1] | state[2] | state[3]) == 0)
      throw std::invalid_argument("Rng::set_state: the all-zero state is not a valid state");
    for (size_t i = 0; i < 4; ++i) s_[i] = state[i];
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace srmt::util
