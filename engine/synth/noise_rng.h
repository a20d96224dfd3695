// A fast, deterministic random source for per-pixel sensor noise: a xoshiro256+ generator and
// standard normal samples drawn from a fixed table of the inverse normal CDF (65536 quantiles).
// The sensor noise needs millions of samples per frame; std::normal_distribution costs a log and a
// square root each, which made the noise model dominate rendering.
#pragma once

#include <array>
#include <cstdint>

namespace grasp::synth {

class NoiseRng {
public:
    explicit NoiseRng(std::uint64_t seed);
    std::uint64_t next();
    /// Uniform in [0, 1).
    double uniform() { return (next() >> 11) * 0x1.0p-53; }
    /// Standard normal (quantised to 65536 levels; the extreme quantiles reach +-4.3).
    float gaussian() { return table()[next() >> 48]; }

private:
    static const std::array<float, 65536>& table();
    std::uint64_t s_[4];
};

}  // namespace grasp::synth
