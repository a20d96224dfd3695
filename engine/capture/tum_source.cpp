// A TUM RGB-D benchmark folder (https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats):
// rgb.txt and depth.txt list "timestamp filename" per line ('#' starts a comment), colour PNGs are
// 8-bit RGB, depth PNGs 16-bit at 5000 per metre, 0 = no reading.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/frame_source.h"
#include "core/errors.h"
#include "core/image_file.h"

namespace fs = std::filesystem;

namespace grasp::capture {

namespace {

constexpr int kTumDepthPerMetre = 5000;

struct Stamped {
    double time_s;
    std::string file;
};

std::vector<Stamped> readList(const fs::path& list) {
    std::ifstream in(list);
    if (!in) throw InputError(list.string() + ": cannot open file");
    std::vector<Stamped> entries;
    int line_no = 0;
    for (std::string line; std::getline(in, line);) {
        ++line_no;
        if (line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r") == std::string::npos) continue;
        std::istringstream fields(line);
        Stamped s;
        if (!(fields >> s.time_s >> s.file) || !std::isfinite(s.time_s))
            throw InputError(list.string() + ": line " + std::to_string(line_no) + " is not 'timestamp filename'");
        entries.push_back(s);
    }
    std::sort(entries.begin(), entries.end(), [](const Stamped& a, const Stamped& b) { return a.time_s < b.time_s; });
    return entries;
}

// Pairs colour and depth as TUM's associate.py does: the closest pairs first, each image once.
std::vector<std::pair<Stamped, Stamped>> associate(const std::vector<Stamped>& rgb, const std::vector<Stamped>& depth,
                                                   double max_gap_s) {
    struct Candidate {
        double gap;
        size_t r, d;
    };
    std::vector<Candidate> candidates;
    size_t lo = 0;
    for (size_t r = 0; r < rgb.size(); ++r) {
        while (lo < depth.size() && depth[lo].time_s < rgb[r].time_s - max_gap_s) ++lo;
        for (size_t d = lo; d < depth.size() && depth[d].time_s <= rgb[r].time_s + max_gap_s; ++d)
            candidates.push_back({std::abs(depth[d].time_s - rgb[r].time_s), r, d});
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& a, const Candidate& b) { return a.gap < b.gap; });
    std::vector<bool> rgb_used(rgb.size()), depth_used(depth.size());
    std::vector<std::pair<size_t, size_t>> chosen;
    for (const Candidate& c : candidates)
        if (!rgb_used[c.r] && !depth_used[c.d]) {
            rgb_used[c.r] = depth_used[c.d] = true;
            chosen.emplace_back(c.r, c.d);
        }
    std::sort(chosen.begin(), chosen.end());
    std::vector<std::pair<Stamped, Stamped>> pairs;
    for (const auto& [r, d] : chosen) pairs.emplace_back(rgb[r], depth[d]);
    return pairs;
}

cv::Mat readImage(const fs::path& file, int type, const char* what) {
    if (!fs::exists(file)) throw InputError(file.string() + ": the " + std::string(what) + " image is missing");
    cv::Mat image = readImageFile(file);
    if (type == CV_8UC3 && image.type() == CV_8UC4) cv::cvtColor(image, image, cv::COLOR_BGRA2BGR);
    if (image.type() != type)
        throw InputError(file.string() + ": the " + what + " image is " + std::to_string(image.channels()) +
                         "-channel of depth code " + std::to_string(image.depth()) + ", expected " +
                         (type == CV_8UC3 ? "8-bit RGB" : "16-bit grey at 5000 per metre"));
    return image;
}

class TumSource : public FrameSource {
public:
    TumSource(fs::path dir, const GivenIntrinsics& k, double max_gap_s) : dir_(std::move(dir)) {
        const std::vector<Stamped> rgb = readList(dir_ / "rgb.txt"), depth = readList(dir_ / "depth.txt");
        if (rgb.empty()) throw InputError((dir_ / "rgb.txt").string() + ": lists no image");
        if (depth.empty())
            throw InputError((dir_ / "depth.txt").string() + ": lists no image: the folder has no depth");
        pairs_ = associate(rgb, depth, max_gap_s);
        stats_.unpaired = static_cast<int>(rgb.size() + depth.size() - 2 * pairs_.size());
        if (pairs_.empty())
            throw InputError(dir_.string() + ": no colour image has a depth image within " + std::to_string(max_gap_s) +
                             " s");
        std::vector<double> intervals;
        for (size_t i = 1; i < pairs_.size(); ++i)
            intervals.push_back(pairs_[i].first.time_s - pairs_[i - 1].first.time_s);
        std::nth_element(intervals.begin(), intervals.begin() + intervals.size() / 2, intervals.end());
        const double median = intervals.empty() ? 0.0 : intervals[intervals.size() / 2];
        const cv::Mat first = readImage(dir_ / pairs_.front().first.file, CV_8UC3, "colour");
        rgbd::RecordingInfo& info = info_.recording;
        info.fps = median > 0 ? 1.0 / median : 30.0;
        info.intrinsics = {first.cols, first.rows, k.fx, k.fy, k.cx, k.cy};
        requireFittingIntrinsics(info.intrinsics, dir_.string());
        info.camera_pose_known = false;
        info.source = "import:tum:" + dir_.string();
        info_.frame_count = static_cast<int>(pairs_.size());
    }
    const SourceInfo& info() const override { return info_; }
    SourceStats stats() const override { return stats_; }

    std::optional<TimedFrame> next() override {
        if (stats_.delivered >= static_cast<int>(pairs_.size())) return std::nullopt;
        const auto& [rgb, depth] = pairs_[static_cast<size_t>(stats_.delivered)];
        TimedFrame f;
        f.time_s = rgb.time_s;
        f.frame.index = stats_.delivered;
        cv::Mat rgb_image = readImage(dir_ / rgb.file, CV_8UC3, "colour");
        f.frame.color = rgb_image;  // imread gives BGR in memory, as RgbdFrame holds it
        const cv::Mat raw = readImage(dir_ / depth.file, CV_16UC1, "depth");
        if (raw.size() != f.frame.color.size())
            throw InputError((dir_ / depth.file).string() + ": the depth image is " + std::to_string(raw.cols) + "x" +
                             std::to_string(raw.rows) + ", its colour image " + rgb.file + " " +
                             std::to_string(f.frame.color.cols) + "x" + std::to_string(f.frame.color.rows));
        // 5000 per metre to millimetres, rounded.
        raw.convertTo(f.frame.depth_mm, CV_16UC1, 1000.0 / kTumDepthPerMetre);
        ++stats_.delivered;
        return f;
    }

private:
    fs::path dir_;
    std::vector<std::pair<Stamped, Stamped>> pairs_;
    SourceInfo info_;
    SourceStats stats_;
};

}  // namespace

std::unique_ptr<FrameSource> openTumFolder(const fs::path& dir, const GivenIntrinsics& intrinsics, double max_gap_s) {
    return std::make_unique<TumSource>(dir, intrinsics, max_gap_s);
}

}  // namespace grasp::capture
