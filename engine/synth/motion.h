// Motion profiles for synthetic movements.
#pragma once

#include <algorithm>

namespace grasp::synth {

/// Minimum-jerk position profile s(t) on [0, 1] (Flash and Hogan, 1985): 10t^3 - 15t^4 + 6t^5.
inline double minimumJerk(double t) {
    t = std::clamp(t, 0.0, 1.0);
    return t * t * t * (10.0 - 15.0 * t + 6.0 * t * t);
}

}  // namespace grasp::synth
