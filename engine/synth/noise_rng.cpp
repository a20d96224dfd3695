#include "synth/noise_rng.h"

#include <cmath>

namespace grasp::synth {
namespace {

std::uint64_t splitmix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

// The inverse of the standard normal CDF by Newton's method on erfc.
double inverseNormalCdf(double p) {
    double x = 0.0;
    for (int i = 0; i < 60; ++i) {
        const double cdf = 0.5 * std::erfc(-x / std::sqrt(2.0));
        const double pdf = std::exp(-0.5 * x * x) / std::sqrt(2.0 * M_PI);
        const double step = (cdf - p) / std::max(pdf, 1e-300);
        x -= step;
        if (std::abs(step) < 1e-12) break;
    }
    return x;
}

}  // namespace

NoiseRng::NoiseRng(std::uint64_t seed) {
    for (auto& s : s_) s = splitmix64(seed);
}

std::uint64_t NoiseRng::next() {
    const std::uint64_t result = s_[0] + s_[3];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
}

const std::array<float, 65536>& NoiseRng::table() {
    static const std::array<float, 65536> quantiles = [] {
        std::array<float, 65536> q{};
        // Symmetric: compute the upper half and mirror it.
        for (int i = 32768; i < 65536; ++i) {
            q[i] = static_cast<float>(inverseNormalCdf((i + 0.5) / 65536.0));
            q[65535 - i] = -q[i];
        }
        return q;
    }();
    return quantiles;
}

}  // namespace grasp::synth
