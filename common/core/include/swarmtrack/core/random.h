#pragma once
/// Deterministic random streams.
///
/// Every random draw in swarmtrack comes from an Rng whose seed is derived from the run seed and a
/// tag (purpose, vehicle, ...), so that a vehicle's noise does not depend on how many other
/// vehicles exist or in which process it runs: the in-process simulator and the distributed
/// services draw the same numbers for the same seed. The generator and the normal transform are our
/// own (xoshiro256++ and the polar method) because std::normal_distribution differs between
/// standard libraries.

#include <array>
#include <cstdint>
#include <initializer_list>

namespace swarmtrack {

/// What a random stream is used for; part of the stream's seed.
enum class StreamPurpose : std::uint64_t {
  kRunSeed = 1,
  kPlacement = 2,
  kBearingNoise = 3,
  kYawNoise = 4,
  kGpsNoise = 5,
  kPatrol = 6,
  kTargetMotion = 7,
  kRadioLoss = 8,
  kRadioDelay = 9,  ///< emulated radio delay jitter, per link (transport Reader)
  kPixelNoise = 10,  ///< chameleon camera pixel noise, per vehicle (common/chameleon)
  kTest = 99,
};

/// SplitMix64 finaliser: a bijective 64-bit mixer.
std::uint64_t Mix64(std::uint64_t x);

/// Derives a stream seed from a root seed and a list of tags.
std::uint64_t DeriveSeed(std::uint64_t root, std::initializer_list<std::uint64_t> tags);

/// A uniform number in [0, 1) that is a pure function of the root seed and the tags (53 bits of
/// DeriveSeed): a draw keyed by what it is about (e.g. which packet on which link), not by how many
/// draws came before it.
inline double KeyedUniform(std::uint64_t root, std::initializer_list<std::uint64_t> tags) {
  return static_cast<double>(DeriveSeed(root, tags) >> 11U) * 0x1.0p-53;
}

/// xoshiro256++ generator with a deterministic standard-normal transform.
class Rng {
 public:
  explicit Rng(std::uint64_t seed);
  /// Stream for (root seed, purpose, index...), e.g. Rng::Stream(seed, kBearingNoise, {vehicle}).
  static Rng Stream(std::uint64_t root, StreamPurpose purpose, std::initializer_list<std::uint64_t> index = {});

  std::uint64_t NextU64();
  /// Uniform in [0, 1).
  double Uniform();
  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi);
  /// Standard normal N(0, 1) (Marsaglia polar method).
  double Normal();
  /// N(mean, sigma^2).
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }
  /// True with probability p.
  bool Bernoulli(double p) { return Uniform() < p; }

 private:
  std::array<std::uint64_t, 4> s_{};
  double spare_normal_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace swarmtrack
