#include "idl/base/nonce.h"

#include <random>

namespace col {

uint64_t NewNonce() {
  std::random_device rd;
  uint64_t x = 0;
  while (x == 0) x = (static_cast<uint64_t>(rd()) << 32) ^ rd();
  return x;
}

}  // namespace col
