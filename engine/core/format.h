// printf-style formatting into a std::string, for messages that carry figures. The compiler checks
// the arguments against the format.
#pragma once

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <string>

namespace grasp {

[[gnu::format(printf, 1, 2)]] inline std::string formatText(const char* format, ...) {
    va_list args;
    va_start(args, format);
    va_list copy;
    va_copy(copy, args);
    const int n = std::vsnprintf(nullptr, 0, format, copy);
    va_end(copy);
    std::string out(n > 0 ? static_cast<size_t>(n) : 0, '\0');
    if (n > 0) std::vsnprintf(out.data(), out.size() + 1, format, args);
    va_end(args);
    return out;
}

/// One figure printed with `format` (one printf conversion for a double), or "-" when it was not
/// measured (not finite).
inline std::string formatFigure(double value, const char* format) {
    if (!std::isfinite(value)) return "-";
    char text[64];
    std::snprintf(text, sizeof text, format, value);
    return text;
}

}  // namespace grasp
