// numpy's legacy RandomState (MT19937 + 53-bit doubles), seeded the way gym <= 0.21
// seeds an environment (SHA-512 of the decimal seed -> init_by_array) or the way
// numpy.random.RandomState(int) seeds itself (init_genrand). A NumpyRandomState is a
// plain value: not thread-safe, one owner; copies are independent streams.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace col::envsim {

// SHA-512 digest of `data` (FIPS 180-4).
std::array<uint8_t, 64> Sha512(std::string_view data);

// gym.utils.seeding.hash_seed(seed): the first 8 digest bytes of SHA-512(str(seed)),
// read little-endian.
uint64_t GymHashSeed(uint64_t seed);

// gym.utils.seeding._int_list_from_bigint(hash_seed(seed)): the 32-bit key words,
// least significant first, with a zero high word dropped ([0] for a zero hash).
std::vector<uint32_t> GymSeedKey(uint64_t seed);

class NumpyRandomState {
 public:
  // Seeded as gym.utils.seeding.np_random(seed) (gym <= 0.21).
  static NumpyRandomState FromGymSeed(uint64_t seed);
  // Seeded as numpy.random.RandomState(seed) with an int seed (legacy init_genrand).
  static NumpyRandomState FromLegacySeed(uint32_t seed);
  // Seeded with MT19937 init_by_array(key). REQUIRES: !key.empty().
  static NumpyRandomState FromKey(std::span<const uint32_t> key);

  // The next raw 32-bit MT19937 output.
  uint32_t NextUint32();
  // numpy random_sample(): a double in [0, 1) with 53 random bits (genrand_res53).
  double NextDouble() {
    const uint32_t a = NextUint32() >> 5, b = NextUint32() >> 6;
    return (a * 67108864.0 + b) / 9007199254740992.0;
  }
  // numpy uniform(lo, hi): lo + (hi - lo) * random_sample().
  double Uniform(double lo, double hi) { return lo + (hi - lo) * NextDouble(); }

 private:
  static constexpr int kStateLen = 624;
  NumpyRandomState() = default;
  void InitGenrand(uint32_t seed);
  void Generate();

  std::array<uint32_t, kStateLen> mt_{};
  int pos_ = kStateLen;
};

}  // namespace col::envsim
