#include "envsim/gym_rng.h"

#include <gtest/gtest.h>

#include <string>

#include "tests/envsim/reference_data.h"

namespace col::envsim {
namespace {

std::string Hex(const std::array<uint8_t, 64>& d) {
  static const char* kDigits = "0123456789abcdef";
  std::string s;
  for (uint8_t b : d) s += std::string{kDigits[b >> 4], kDigits[b & 15]};
  return s;
}

TEST(Sha512, KnownVectors) {
  EXPECT_EQ(Hex(Sha512("")),
            "cf83e1357eefb8bdf1542850d66d8007d620e4050b5715dc83f4a921d36ce9ce"
            "47d0d13c5d85f2b0ff8318d2877eec2f63b931bd47417a81a538327af927da3e");
  EXPECT_EQ(Hex(Sha512("abc")),
            "ddaf35a193617abacc417349ae20413112e6fa4e89a97ea20a9eeee64b55d39a"
            "2192992a274fc1a836ba3c23a3feebbd454d4423643ce80e2a9ac94fa54ca49f");
  // Two blocks of padding (112 <= length mod 128).
  EXPECT_EQ(Hex(Sha512("abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmno"
                       "ijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu")),
            "8e959b75dae313da8cf4f72814fc143f8f7779c6eb9f7fa17299aeadb6889018"
            "501d289e4900f7e4331b99dec4b5433ac7d329eeb6dd26545e96e55b874be909");
}

TEST(GymRng, MatchesReferenceVectorsExactly) {
  const auto csv = testing::ReadReferenceCsv("rng_vectors.csv");
  ASSERT_GE(csv.rows.size(), 10u);
  for (size_t r = 0; r < csv.rows.size(); ++r) {
    const uint64_t seed = std::stoull(csv.Get(r, "seed"));
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_EQ(GymHashSeed(seed), std::stoull(csv.Get(r, "hash_seed_u64")));
    const std::vector<uint32_t> key = GymSeedKey(seed);
    ASSERT_GE(key.size(), 1u);
    EXPECT_EQ(key[0], std::stoul(csv.Get(r, "key_word0")));
    if (!csv.Get(r, "key_word1").empty()) {
      ASSERT_EQ(key.size(), 2u);
      EXPECT_EQ(key[1], std::stoul(csv.Get(r, "key_word1")));
    }
    NumpyRandomState rng = NumpyRandomState::FromGymSeed(seed);
    for (int i = 0; i < 20; ++i) {
      // Exact: the CSV prints 17 significant digits, which round-trip a double.
      EXPECT_EQ(rng.NextDouble(), csv.Num(r, "res53_" + std::to_string(i))) << "draw " << i;
    }
  }
}

TEST(GymRng, LegacySeedMatchesMt19937Reference) {
  // The MT19937 reference: init_genrand(5489) gives 3499211612 first, and the
  // 10000th output is 4123659995 (C++ std::mt19937's published check value).
  NumpyRandomState rng = NumpyRandomState::FromLegacySeed(5489);
  EXPECT_EQ(rng.NextUint32(), 3499211612u);
  for (int i = 1; i < 9999; ++i) rng.NextUint32();
  EXPECT_EQ(rng.NextUint32(), 4123659995u);
}

TEST(GymRng, LegacySeedZeroMatchesNumpy) {
  // numpy.random.RandomState(0).random_sample() == 0.5488135039273248.
  NumpyRandomState rng = NumpyRandomState::FromLegacySeed(0);
  EXPECT_EQ(rng.NextDouble(), 0.5488135039273248);
  EXPECT_EQ(rng.NextDouble(), 0.7151893663724195);
}

}  // namespace
}  // namespace col::envsim
