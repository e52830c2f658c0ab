// The project's one seeded random source. Every random choice takes a seed, and
// the transforms below are written out (not std::*_distribution, whose output
// differs between standard libraries) so the same seed gives the same numbers
// on every platform.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>

namespace bimodal {

// SplitMix64's output step (Steele, Lea and Flood 2014): maps neighbouring
// seeds (1, 2, 3, ...) to unrelated ones, for deriving one seed per purpose.
inline uint64_t SplitMix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// FNV-1a of `text`: a hash that is the same on every host and standard
// library (std::hash is not), for seeds and folds derived from names.
inline uint64_t StableHash(std::string_view text) {
  uint64_t hash = 14695981039346656037ULL;
  for (const char c : text) hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  return hash;
}

class Random {
 public:
  explicit Random(uint64_t seed) : engine_(seed) {}

  uint64_t NextU64() { return engine_(); }
  // Uniform in [0, 1), 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double low, double high) { return low + (high - low) * Uniform(); }
  // Uniform integer in [low, high], without modulo bias (draws below
  // 2^64 mod range are rejected).
  int64_t UniformInt(int64_t low, int64_t high);
  // Gaussian by the Marsaglia polar method.
  double Normal(double mean, double sigma);

  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace bimodal
