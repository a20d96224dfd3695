// A folder of organised XYZRGB(A) PCD clouds, one per frame (PCL's grabbers write them so:
// ../shared/data/pcl/grabber_seq is a real one). An organised cloud is the depth image back-projected
// through the camera: pixel (u, v) holds (x, y, z) with u = fx x / z + cx, v = fy y / z + cy.
#include <algorithm>
#include <cmath>
#include <ctime>
#include <regex>
#include <vector>

#include "capture/depth_units.h"
#include "capture/frame_source.h"
#include "core/errors.h"
#include "perception/pcd_io.h"

namespace fs = std::filesystem;

namespace grasp::capture {

namespace {

// The intrinsics whose projection puts each finite point of the organised cloud on its pixel:
// least squares of u against x/z and v against y/z. Throws where too few points are finite.
rgbd::PinholeIntrinsics fitIntrinsics(const perception::PcdCloud& cloud, const fs::path& file) {
    // Sums for the two 1-D regressions u = fx a + cx (a = x/z) and v = fy b + cy (b = y/z).
    double n = 0, sa = 0, saa = 0, su = 0, sau = 0, sb = 0, sbb = 0, sv = 0, sbv = 0;
    for (int v = 0; v < cloud.height; ++v)
        for (int u = 0; u < cloud.width; ++u) {
            const Eigen::Vector3f& p = cloud.points[static_cast<size_t>(v * cloud.width + u)];
            if (!std::isfinite(p.z()) || p.z() <= 0) continue;
            const double a = p.x() / p.z(), b = p.y() / p.z();
            n += 1, sa += a, saa += a * a, su += u, sau += a * u;
            sb += b, sbb += b * b, sv += v, sbv += b * v;
        }
    const double den_a = n * saa - sa * sa, den_b = n * sbb - sb * sb;
    if (n < 100 || den_a <= 0 || den_b <= 0)
        throw InputError(file.string() + ": too few valid points (" + std::to_string(static_cast<long>(n)) +
                         ") to find the camera's intrinsics; give them with --intrinsics fx,fy,cx,cy");
    rgbd::PinholeIntrinsics k;
    k.width = cloud.width;
    k.height = cloud.height;
    k.fx = (n * sau - sa * su) / den_a;
    k.cx = (su - k.fx * sa) / n;
    k.fy = (n * sbv - sb * sv) / den_b;
    k.cy = (sv - k.fy * sb) / n;
    return k;
}

// Seconds since the epoch from PCL's grabber name frame_20121214T142255.814212.pcd; NaN otherwise.
double timeFromName(const std::string& name) {
    static const std::regex pattern(R"((\d{4})(\d{2})(\d{2})T(\d{2})(\d{2})(\d{2})(\.\d+)?)");
    std::smatch m;
    if (!std::regex_search(name, m, pattern)) return NAN;
    std::tm t{};
    t.tm_year = std::stoi(m[1]) - 1900;
    t.tm_mon = std::stoi(m[2]) - 1;
    t.tm_mday = std::stoi(m[3]);
    t.tm_hour = std::stoi(m[4]);
    t.tm_min = std::stoi(m[5]);
    t.tm_sec = std::stoi(m[6]);
    return static_cast<double>(timegm(&t)) + (m[7].matched ? std::stod(m[7]) : 0.0);
}

class PcdSequenceSource : public FrameSource {
public:
    PcdSequenceSource(const fs::path& dir, const GivenIntrinsics& given, double fallback_fps) {
        if (!fs::is_directory(dir)) throw InputError(dir.string() + ": not a folder of PCD clouds");
        for (const auto& e : fs::directory_iterator(dir))
            if (e.path().extension() == ".pcd") files_.push_back(e.path());
        std::sort(files_.begin(), files_.end());
        if (files_.empty()) throw InputError(dir.string() + ": holds no .pcd file");
        for (const fs::path& f : files_) times_.push_back(timeFromName(f.filename().string()));
        const bool named_times = std::all_of(times_.begin(), times_.end(), [](double t) { return std::isfinite(t); });
        for (size_t i = 0; i < times_.size(); ++i)
            if (!named_times) times_[i] = static_cast<double>(i) / fallback_fps;

        const perception::PcdCloud first = readChecked(files_.front());
        rgbd::RecordingInfo& info = info_.recording;
        info.intrinsics = given.given ? rgbd::PinholeIntrinsics{first.width, first.height, given.fx,
                                                                given.fy,    given.cx,     given.cy}
                                      : fitIntrinsics(first, files_.front());
        requireFittingIntrinsics(info.intrinsics, dir.string());
        const double span = times_.back() - times_.front();
        info.fps = files_.size() > 1 && span > 0 ? (files_.size() - 1) / span : fallback_fps;
        info.camera_pose_known = false;
        info.source = "import:pcd:" + dir.string();
        info_.frame_count = static_cast<int>(files_.size());
        width_ = first.width;
        height_ = first.height;
    }
    const SourceInfo& info() const override { return info_; }
    SourceStats stats() const override { return stats_; }

    std::optional<TimedFrame> next() override {
        const auto index = static_cast<size_t>(stats_.delivered);
        if (index >= files_.size()) return std::nullopt;
        const perception::PcdCloud cloud = readChecked(files_[index]);
        if (cloud.width != width_ || cloud.height != height_)
            throw InputError(files_[index].string() + ": the cloud is " + std::to_string(cloud.width) + "x" +
                             std::to_string(cloud.height) + ", the sequence's first " + std::to_string(width_) + "x" +
                             std::to_string(height_));
        TimedFrame f;
        f.time_s = times_[index];
        f.frame.index = stats_.delivered;
        f.frame.color = cv::Mat(height_, width_, CV_8UC3);
        f.frame.depth_mm = cv::Mat(height_, width_, CV_16UC1, cv::Scalar(0));
        for (int v = 0; v < height_; ++v)
            for (int u = 0; u < width_; ++u) {
                const size_t i = static_cast<size_t>(v * width_ + u);
                f.frame.color.at<cv::Vec3b>(v, u) = cloud.bgr[i];
                f.frame.depth_mm.at<std::uint16_t>(v, u) = millimetresOf(cloud.points[i].z());
            }
        ++stats_.delivered;
        return f;
    }

private:
    static perception::PcdCloud readChecked(const fs::path& file) {
        perception::PcdCloud cloud = perception::readPcd(file);
        if (!cloud.organized())
            throw InputError(file.string() + ": the cloud is not organised (" + std::to_string(cloud.width) + "x" +
                             std::to_string(cloud.height) + "): a frame needs the camera's pixel grid");
        if (!cloud.has_color) throw InputError(file.string() + ": the cloud has no rgb or rgba field: no colour image");
        return cloud;
    }

    std::vector<fs::path> files_;
    std::vector<double> times_;
    int width_ = 0, height_ = 0;
    SourceInfo info_;
    SourceStats stats_;
};

}  // namespace

std::unique_ptr<FrameSource> openPcdSequence(const fs::path& dir, const GivenIntrinsics& intrinsics,
                                             double fallback_fps) {
    return std::make_unique<PcdSequenceSource>(dir, intrinsics, fallback_fps);
}

}  // namespace grasp::capture
