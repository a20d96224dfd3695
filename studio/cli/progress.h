// Progress of long work, and the messages printed around it, on stderr. On a terminal the
// progress is one line rewritten in place; in a log file (stderr not a terminal) it is one line
// at each tenth of the work, so the log stays readable. A message always starts a line of its own:
// an open progress line is ended first, so an error is never glued to "observing: 10/40".
#pragma once

#include <string>

#include "rgbd/recording.h"

namespace grasp::cli {

/// One piece of long work, shown as "label: done/total [detail]". Thread-safe: teach reports from
/// its worker threads.
class ProgressLine {
public:
    explicit ProgressLine(std::string label);
    void update(int done, int total, const std::string& detail = "");

private:
    std::string label_;
    int last_tenth_ = -1;  ///< off a terminal: the last tenth of the work a line was written for
};

/// A ProgressFn that shows a ProgressLine with this label.
rgbd::ProgressFn progressLine(const std::string& label);

/// Prints `line` on stderr as a line of its own, ending an open progress line first.
void message(const std::string& line);

/// Ends an open progress line (the work stopped before its end).
void endProgressLine();

}  // namespace grasp::cli
