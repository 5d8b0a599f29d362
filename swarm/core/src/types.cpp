#include "vmcs/swarm/types.hpp"

namespace vmcs::swarm {

Rng makeStream(std::uint64_t seed, std::uint64_t stream, std::uint64_t substream) {
  // seed_seq mixes all words, so nearby (seed, stream, substream) give unrelated states.
  std::seed_seq seq{static_cast<std::uint32_t>(seed),      static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(stream),    static_cast<std::uint32_t>(stream >> 32),
                    static_cast<std::uint32_t>(substream), static_cast<std::uint32_t>(substream >> 32)};
  return Rng(seq);
}

}  // namespace vmcs::swarm
