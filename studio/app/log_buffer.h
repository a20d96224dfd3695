// The studio's log: what every action did, shown in the log panel and echoed to stderr.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

namespace grasp::studio {

enum class LogLevel { Info, Warning, Error };

struct LogLine {
    LogLevel level;
    std::string text;
};

class LogBuffer {
public:
    void add(LogLevel level, std::string text) {
        if (echo_) std::fprintf(stderr, "%s%s\n", prefix(level), text.c_str());
        lines_.push_back({level, std::move(text)});
        if (lines_.size() > kMaxLines) lines_.erase(lines_.begin(), lines_.begin() + (lines_.size() - kMaxLines));
    }
    void info(std::string text) { add(LogLevel::Info, std::move(text)); }
    void warning(std::string text) { add(LogLevel::Warning, std::move(text)); }
    void error(std::string text) { add(LogLevel::Error, std::move(text)); }
    const std::vector<LogLine>& lines() const { return lines_; }
    void clear() { lines_.clear(); }
    void setEcho(bool echo) { echo_ = echo; }

private:
    static const char* prefix(LogLevel level) {
        return level == LogLevel::Error ? "error: " : level == LogLevel::Warning ? "warning: " : "";
    }
    static constexpr size_t kMaxLines = 2000;
    std::vector<LogLine> lines_;
    bool echo_ = true;
};

}  // namespace grasp::studio
