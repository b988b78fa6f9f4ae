// Counter-based random numbers: every draw is a pure function of (seed, stream, index), so a
// batch can be drawn in any order, on any number of threads, and a resumed run needs only the
// epoch number to continue the same sequence.
#ifndef GLEAN_BASE_COUNTER_RNG_H_
#define GLEAN_BASE_COUNTER_RNG_H_

#include <cstdint>

namespace glean {

// The SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mixer.
inline uint64_t Mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// A value type; thread-safe (it has no mutable state).
class CounterRng {
 public:
  CounterRng(uint64_t seed, uint64_t stream) : key_(Mix64(Mix64(seed) ^ Mix64(stream + 1))) {}

  // A stream derived from this one, e.g. one per epoch or per purpose.
  CounterRng Substream(uint64_t stream) const { return CounterRng(key_, stream); }

  uint64_t Bits(uint64_t index) const { return Mix64(key_ ^ Mix64(index)); }

  // Uniform in (0, 1]: never 0, so its logarithm is finite.
  double Uniform(uint64_t index) const {
    return static_cast<double>((Bits(index) >> 11) + 1) * 0x1.0p-53;
  }

 private:
  uint64_t key_;
};

}  // namespace glean

#endif  // GLEAN_BASE_COUNTER_RNG_H_
