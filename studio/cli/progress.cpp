#include "cli/progress.h"

#include <cstdio>
#include <memory>
#include <mutex>

#include <unistd.h>

namespace grasp::cli {

namespace {

std::mutex& outputMutex() {
    static std::mutex m;
    return m;
}

bool line_open = false;  // a progress line on the terminal waits for its end; guarded by outputMutex()

bool stderrIsTerminal() {
    static const bool tty = ::isatty(STDERR_FILENO) == 1;
    return tty;
}

void endOpenLine() {
    if (!line_open) return;
    std::fputc('\n', stderr);
    line_open = false;
}

}  // namespace

ProgressLine::ProgressLine(std::string label) : label_(std::move(label)) {}

void ProgressLine::update(int done, int total, const std::string& detail) {
    const std::lock_guard<std::mutex> lock(outputMutex());
    const std::string suffix = detail.empty() ? "" : " " + detail;
    if (total <= 0) {
        // A live stream: no end known. A count in place, or off a terminal a line every 100.
        if (stderrIsTerminal()) {
            std::fprintf(stderr, "\r%s: %d%-40s", label_.c_str(), done, suffix.c_str());
            line_open = true;
        } else if (done % 100 == 0) {
            std::fprintf(stderr, "%s: %d%s\n", label_.c_str(), done, suffix.c_str());
        }
    } else if (stderrIsTerminal()) {
        // Padded so a shorter detail overwrites a longer one.
        std::fprintf(stderr, "\r%s: %d/%d%-40s", label_.c_str(), done, total, suffix.c_str());
        line_open = done < total;
        if (!line_open) std::fputc('\n', stderr);
    } else {
        const int tenth = total > 0 ? static_cast<int>(10LL * done / total) : 10;
        if (tenth <= last_tenth_ && done < total) return;
        last_tenth_ = tenth;
        std::fprintf(stderr, "%s: %d/%d%s\n", label_.c_str(), done, total, suffix.c_str());
    }
    std::fflush(stderr);
}

rgbd::ProgressFn progressLine(const std::string& label) {
    auto line = std::make_shared<ProgressLine>(label);
    return [line](int done, int total) {
        line->update(done, total);
        return true;
    };
}

void message(const std::string& text) {
    const std::lock_guard<std::mutex> lock(outputMutex());
    endOpenLine();
    std::fprintf(stderr, "%s\n", text.c_str());
    std::fflush(stderr);
}

void endProgressLine() {
    const std::lock_guard<std::mutex> lock(outputMutex());
    endOpenLine();
    std::fflush(stderr);
}

}  // namespace grasp::cli
