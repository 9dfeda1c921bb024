#include "envsim/gym_rng.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "idl/base/status.h"

namespace col::envsim {
namespace {

constexpr std::array<uint64_t, 80> kSha512K = {
    0x428a2f98d728ae22, 0x7137449123ef65cd, 0xb5c0fbcfec4d3b2f, 0xe9b5dba58189dbbc,
    0x3956c25bf348b538, 0x59f111f1b605d019, 0x923f82a4af194f9b, 0xab1c5ed5da6d8118,
    0xd807aa98a3030242, 0x12835b0145706fbe, 0x243185be4ee4b28c, 0x550c7dc3d5ffb4e2,
    0x72be5d74f27b896f, 0x80deb1fe3b1696b1, 0x9bdc06a725c71235, 0xc19bf174cf692694,
    0xe49b69c19ef14ad2, 0xefbe4786384f25e3, 0x0fc19dc68b8cd5b5, 0x240ca1cc77ac9c65,
    0x2de92c6f592b0275, 0x4a7484aa6ea6e483, 0x5cb0a9dcbd41fbd4, 0x76f988da831153b5,
    0x983e5152ee66dfab, 0xa831c66d2db43210, 0xb00327c898fb213f, 0xbf597fc7beef0ee4,
    0xc6e00bf33da88fc2, 0xd5a79147930aa725, 0x06ca6351e003826f, 0x142929670a0e6e70,
    0x27b70a8546d22ffc, 0x2e1b21385c26c926, 0x4d2c6dfc5ac42aed, 0x53380d139d95b3df,
    0x650a73548baf63de, 0x766a0abb3c77b2a8, 0x81c2c92e47edaee6, 0x92722c851482353b,
    0xa2bfe8a14cf10364, 0xa81a664bbc423001, 0xc24b8b70d0f89791, 0xc76c51a30654be30,
    0xd192e819d6ef5218, 0xd69906245565a910, 0xf40e35855771202a, 0x106aa07032bbd1b8,
    0x19a4c116b8d2d0c8, 0x1e376c085141ab53, 0x2748774cdf8eeb99, 0x34b0bcb5e19b48a8,
    0x391c0cb3c5c95a63, 0x4ed8aa4ae3418acb, 0x5b9cca4f7763e373, 0x682e6ff3d6b2b8a3,
    0x748f82ee5defb2fc, 0x78a5636f43172f60, 0x84c87814a1f0ab72, 0x8cc702081a6439ec,
    0x90befffa23631e28, 0xa4506cebde82bde9, 0xbef9a3f7b2c67915, 0xc67178f2e372532b,
    0xca273eceea26619c, 0xd186b8c721c0c207, 0xeada7dd6cde0eb1e, 0xf57d4f7fee6ed178,
    0x06f067aa72176fba, 0x0a637dc5a2c898a6, 0x113f9804bef90dae, 0x1b710b35131c471b,
    0x28db77f523047d84, 0x32caab7b40c72493, 0x3c9ebe0a15c9bebc, 0x431d67c49c100d4c,
    0x4cc5d4becb3e42b6, 0x597f299cfc657e2a, 0x5fcb6fab3ad6faec, 0x6c44198c4a475817};

constexpr uint64_t Rotr(uint64_t x, int n) { return (x >> n) | (x << (64 - n)); }

void Sha512Block(const uint8_t* block, std::array<uint64_t, 8>& h) {
  std::array<uint64_t, 80> w;
  for (int t = 0; t < 16; ++t) {
    uint64_t v = 0;
    for (int b = 0; b < 8; ++b) v = (v << 8) | block[8 * t + b];
    w[t] = v;
  }
  for (int t = 16; t < 80; ++t) {
    const uint64_t s0 = Rotr(w[t - 15], 1) ^ Rotr(w[t - 15], 8) ^ (w[t - 15] >> 7);
    const uint64_t s1 = Rotr(w[t - 2], 19) ^ Rotr(w[t - 2], 61) ^ (w[t - 2] >> 6);
    w[t] = w[t - 16] + s0 + w[t - 7] + s1;
  }
  uint64_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4], f = h[5], g = h[6], hh = h[7];
  for (int t = 0; t < 80; ++t) {
    const uint64_t s1 = Rotr(e, 14) ^ Rotr(e, 18) ^ Rotr(e, 41);
    const uint64_t ch = (e & f) ^ (~e & g);
    const uint64_t t1 = hh + s1 + ch + kSha512K[t] + w[t];
    const uint64_t s0 = Rotr(a, 28) ^ Rotr(a, 34) ^ Rotr(a, 39);
    const uint64_t maj = (a & b) ^ (a & c) ^ (b & c);
    const uint64_t t2 = s0 + maj;
    hh = g;
    g = f;
    f = e;
    e = d + t1;
    d = c;
    c = b;
    b = a;
    a = t1 + t2;
  }
  h[0] += a, h[1] += b, h[2] += c, h[3] += d, h[4] += e, h[5] += f, h[6] += g, h[7] += hh;
}

}  // namespace

std::array<uint8_t, 64> Sha512(std::string_view data) {
  std::array<uint64_t, 8> h = {0x6a09e667f3bcc908, 0xbb67ae8584caa73b, 0x3c6ef372fe94f82b,
                               0xa54ff53a5f1d36f1, 0x510e527fade682d1, 0x9b05688c2b3e6c1f,
                               0x1f83d9abfb41bd6b, 0x5be0cd19137e2179};
  const auto* bytes = reinterpret_cast<const uint8_t*>(data.data());
  size_t n = data.size();
  size_t off = 0;
  for (; n - off >= 128; off += 128) Sha512Block(bytes + off, h);
  // Padding: 0x80, zeros, then the 128-bit big-endian bit length (the high 64 bits
  // are zero for any string this process can hold).
  std::array<uint8_t, 256> tail{};
  const size_t rest = n - off;
  std::memcpy(tail.data(), bytes + off, rest);
  tail[rest] = 0x80;
  const size_t tail_len = rest + 1 + 16 <= 128 ? 128 : 256;
  const uint64_t bits = static_cast<uint64_t>(n) * 8;
  for (int b = 0; b < 8; ++b) tail[tail_len - 1 - b] = static_cast<uint8_t>(bits >> (8 * b));
  for (size_t o = 0; o < tail_len; o += 128) Sha512Block(tail.data() + o, h);
  std::array<uint8_t, 64> digest;
  for (int i = 0; i < 8; ++i) {
    for (int b = 0; b < 8; ++b) digest[8 * i + b] = static_cast<uint8_t>(h[i] >> (56 - 8 * b));
  }
  return digest;
}

uint64_t GymHashSeed(uint64_t seed) {
  const std::array<uint8_t, 64> digest = Sha512(std::to_string(seed));
  uint64_t v = 0;
  for (int b = 7; b >= 0; --b) v = (v << 8) | digest[b];
  return v;
}

std::vector<uint32_t> GymSeedKey(uint64_t seed) {
  uint64_t v = GymHashSeed(seed);
  if (v == 0) return {0};
  std::vector<uint32_t> key;
  while (v > 0) {
    key.push_back(static_cast<uint32_t>(v & 0xffffffffu));
    v >>= 32;
  }
  return key;
}

NumpyRandomState NumpyRandomState::FromGymSeed(uint64_t seed) {
  const std::vector<uint32_t> key = GymSeedKey(seed);
  return FromKey(key);
}

NumpyRandomState NumpyRandomState::FromLegacySeed(uint32_t seed) {
  NumpyRandomState r;
  r.InitGenrand(seed);
  return r;
}

NumpyRandomState NumpyRandomState::FromKey(std::span<const uint32_t> key) {
  COL_CHECK(!key.empty());
  NumpyRandomState r;
  r.InitGenrand(19650218u);
  auto& mt = r.mt_;
  size_t i = 1, j = 0;
  for (size_t k = std::max<size_t>(kStateLen, key.size()); k > 0; --k) {
    mt[i] =
        (mt[i] ^ ((mt[i - 1] ^ (mt[i - 1] >> 30)) * 1664525u)) + key[j] + static_cast<uint32_t>(j);
    ++i, ++j;
    if (i >= kStateLen) {
      mt[0] = mt[kStateLen - 1];
      i = 1;
    }
    if (j >= key.size()) j = 0;
  }
  for (size_t k = kStateLen - 1; k > 0; --k) {
    mt[i] = (mt[i] ^ ((mt[i - 1] ^ (mt[i - 1] >> 30)) * 1566083941u)) - static_cast<uint32_t>(i);
    ++i;
    if (i >= kStateLen) {
      mt[0] = mt[kStateLen - 1];
      i = 1;
    }
  }
  mt[0] = 0x80000000u;
  r.pos_ = kStateLen;
  return r;
}

void NumpyRandomState::InitGenrand(uint32_t seed) {
  mt_[0] = seed;
  for (int i = 1; i < kStateLen; ++i) {
    mt_[i] = 1812433253u * (mt_[i - 1] ^ (mt_[i - 1] >> 30)) + static_cast<uint32_t>(i);
  }
  pos_ = kStateLen;
}

void NumpyRandomState::Generate() {
  constexpr int kM = 397;
  constexpr uint32_t kUpper = 0x80000000u, kLower = 0x7fffffffu, kMatrixA = 0x9908b0dfu;
  for (int i = 0; i < kStateLen; ++i) {
    const uint32_t y = (mt_[i] & kUpper) | (mt_[(i + 1) % kStateLen] & kLower);
    mt_[i] = mt_[(i + kM) % kStateLen] ^ (y >> 1) ^ ((y & 1u) ? kMatrixA : 0u);
  }
  pos_ = 0;
}

uint32_t NumpyRandomState::NextUint32() {
  if (pos_ >= kStateLen) Generate();
  uint32_t y = mt_[pos_++];
  y ^= y >> 11;
  y ^= (y << 7) & 0x9d2c5680u;
  y ^= (y << 15) & 0xefc60000u;
  y ^= y >> 18;
  return y;
}

}  // namespace col::envsim
