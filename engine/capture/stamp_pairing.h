// Colour and depth arrive as two streams; a frame is one of each taken together. The two at the
// front of their queues pair when their stamps are within the tolerance; otherwise the older one has
// no partner (later ones are further from it) and is counted unpaired. Used by the ros and bag sources.
#pragma once

#include <cmath>
#include <deque>
#include <optional>
#include <utility>

namespace grasp::capture {

template <class Color, class Depth, class StampOf>
std::optional<std::pair<Color, Depth>> pairFront(std::deque<Color>& color, std::deque<Depth>& depth, double tolerance_s,
                                                 StampOf stamp_of, int& unpaired) {
    while (!color.empty() && !depth.empty()) {
        const double tc = stamp_of(color.front()), td = stamp_of(depth.front());
        if (std::abs(tc - td) <= tolerance_s) {
            std::pair<Color, Depth> pair{std::move(color.front()), std::move(depth.front())};
            color.pop_front();
            depth.pop_front();
            return pair;
        }
        if (tc < td) color.pop_front();
        else depth.pop_front();
        ++unpaired;
    }
    return std::nullopt;
}

}  // namespace grasp::capture
