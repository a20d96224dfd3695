#include "perception/scene_model.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/format.h"
#include "perception/kinect_noise.h"
#include "rgbd/organized_cloud.h"

namespace grasp::perception {
namespace {

SegmentOptions sceneSegmentOptions(const rgbd::RecordingInfo& info, const SceneModelOptions& o) {
    SegmentOptions s = o.segment;
    s.crop_min = o.work_area.min_W;
    s.crop_max = o.work_area.max_W;
    s.viewpoint = info.X_WC.translation();
    s.plane.axis = Eigen::Vector3d::UnitZ();
    s.image_width = info.intrinsics.width;  // the reference frame's cloud is organised
    return s;
}

// Fraction of pixels valid in both frames whose depth differs by more than the noise threshold.
double changedFraction(const cv::Mat& a, const cv::Mat& b) {
    int both = 0, changed = 0;
    for (int v = 0; v < a.rows; ++v) {
        const auto* pa = a.ptr<std::uint16_t>(v);
        const auto* pb = b.ptr<std::uint16_t>(v);
        for (int u = 0; u < a.cols; ++u) {
            if (!pa[u] || !pb[u]) continue;
            ++both;
            const double z = 0.001 * pa[u];
            changed += std::abs(int(pa[u]) - int(pb[u])) > 1000.0 * depthChangeThreshold(z);
        }
    }
    return both ? double(changed) / both : 1.0;
}

int skinPixelsInWorkArea(const rgbd::RgbdFrame& f, const rgbd::RecordingInfo& info, const SceneModelOptions& o) {
    const auto& K = info.intrinsics;
    int count = 0;
    for (int v = 0; v < f.depth_mm.rows; ++v) {
        const auto* d = f.depth_mm.ptr<std::uint16_t>(v);
        const auto* c = f.color.ptr<cv::Vec3b>(v);
        for (int u = 0; u < f.depth_mm.cols; ++u) {
            if (!d[u] || !o.skin(c[u][0], c[u][1], c[u][2])) continue;
            const Eigen::Vector3d p = info.X_WC * K.backProject(u, v, info.depth_unit_m * d[u]);
            if ((p.array() >= o.work_area.min_W.array()).all() && (p.array() <= o.work_area.max_W.array()).all())
                ++count;
        }
    }
    return count;
}

// The reference point at pixel p, its depth averaged over its neighbourhood on the same surface.
// The contact box and the grasp width are extremes and differences of extremes: over a thousand
// points, the Kinect's noise and its disparity steps (about 1 mm and 1.4 mm at 0.7 m after the
// 5-frame median) put them 2-3 mm out. A 5 x 5 mean is a fifth as noisy; the band keeps a surface
// behind an edge out of it.
Eigen::Vector3f smoothedPointW(const SceneModel& m, int p, const SceneModelOptions& o) {
    const auto& K = m.info.intrinsics;
    const cv::Mat& depth = m.reference_depth_mm;
    const int u = p % K.width, v = p / K.width, r = o.object_smooth_radius_px;
    const int own = depth.at<std::uint16_t>(v, u);
    const int band = static_cast<int>(std::lround(o.object_smooth_band_m / m.info.depth_unit_m));
    long sum = 0;
    int n = 0;
    for (int y = std::max(0, v - r); y <= std::min(K.height - 1, v + r); ++y)
        for (int x = std::max(0, u - r); x <= std::min(K.width - 1, u + r); ++x) {
            const int d = depth.at<std::uint16_t>(y, x);
            if (d && std::abs(d - own) <= band) sum += d, ++n;
        }
    const double z = m.info.depth_unit_m * static_cast<double>(sum) / n;
    const Eigen::Vector3d c((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
    return (m.info.X_WC * c).cast<float>();
}

// Walks down from each seen object point to the table in steps of `step`, keeping the samples
// that the reference depth puts behind what the camera sees there (so they may be material), one
// per voxel of that size. A sample the camera sees past is free space and is dropped.
void fillHiddenUnderObject(SceneModel& m, double step) {
    const auto& K = m.info.intrinsics;
    const Eigen::Isometry3f X_CW = m.info.X_WC.inverse().cast<float>();
    const Eigen::Vector3f n = m.table_W.normal.cast<float>();
    const float d0 = static_cast<float>(m.table_W.offset);
    const float s = static_cast<float>(step);
    std::unordered_set<std::uint64_t> taken;
    auto key = [&](const Eigen::Vector3f& p) {
        const Eigen::Vector3i c = (p / s).array().floor().cast<int>();
        return (static_cast<std::uint64_t>(c.x() & 0x1fffff) << 42) |
               (static_cast<std::uint64_t>(c.y() & 0x1fffff) << 21) | static_cast<std::uint64_t>(c.z() & 0x1fffff);
    };
    for (const auto& p : m.object_points_W) taken.insert(key(p));
    for (const auto& top : m.object_points_W) {
        for (Eigen::Vector3f q = top - s * n; n.dot(q) + d0 > 0.5f * s; q -= s * n) {
            const Eigen::Vector3f c = X_CW * q;
            if (c.z() <= 0) break;
            const int u = static_cast<int>(std::lround(K.fx * c.x() / c.z() + K.cx));
            const int v = static_cast<int>(std::lround(K.fy * c.y() / c.z() + K.cy));
            if (u < 0 || v < 0 || u >= K.width || v >= K.height) continue;
            const auto seen = m.reference_depth_mm.at<std::uint16_t>(v, u);
            if (seen && m.info.depth_unit_m * seen > c.z() + s) continue;  // the camera sees past it
            if (taken.insert(key(q)).second) m.object_hidden_W.push_back(q);
        }
    }
}

// The object's low surface (SceneModel::object_low_pixels) from the segmentation's labels.
void findLowSurface(SceneModel& m, const rgbd::OrganizedCloud& cloud_W, const std::vector<int>& labels,
                    const SceneModelOptions& o) {
    if (o.low_surface_k_sigma <= 0) return;
    const auto& K = m.info.intrinsics;
    cv::Mat inside = cv::Mat::zeros(K.height, K.width, CV_8UC1);
    for (const ObjectCluster& object : m.objects) {
        std::vector<cv::Point> pixels, hull;
        for (size_t i = 0; i < labels.size(); ++i)
            if (labels[i] == objectLabel(object.id))
                pixels.emplace_back(static_cast<int>(i) % K.width, static_cast<int>(i) / K.width);
        if (pixels.size() < 3) continue;
        cv::convexHull(pixels, hull);
        cv::fillConvexPoly(inside, hull, cv::Scalar(255));
    }
    const Eigen::Vector3f n = m.table_W.normal.cast<float>();
    const float d0 = static_cast<float>(m.table_W.offset);
    const double top = o.segment.object_min_height_m;
    for (size_t i = 0; i < labels.size(); ++i) {
        if (labels[i] > kLabelTable || !inside.data[i]) continue;
        const std::uint16_t d = reinterpret_cast<const std::uint16_t*>(m.reference_depth_mm.data)[i];
        if (!d || !cloud_W.points[i].allFinite()) continue;
        const double z = d * m.info.depth_unit_m;
        const double noise = kinectSigmaZ(z) + 0.5 * kinectDepthStep(z);
        const double h = n.dot(cloud_W.points[i]) + d0;
        if (h < o.low_surface_k_sigma * noise || h >= top) continue;
        m.object_low_pixels.push_back(static_cast<int>(i));
        m.object_low_points_W.push_back(smoothedPointW(m, static_cast<int>(i), o));
    }
}

}  // namespace

void checkRecordingGeometry(const rgbd::RecordingInfo& info, const std::string& where) {
    if (!info.X_WC.matrix().allFinite()) throw InputError(where + ": X_WC is not finite");
    const auto& K = info.intrinsics;
    if (!(K.fx > 0 && K.fy > 0 && std::isfinite(K.cx) && std::isfinite(K.cy)))
        throw InputError(where + ": intrinsics must have positive, finite focal lengths");
}

StillStartWatch::StillStartWatch(const rgbd::RecordingInfo& info, const SceneModelOptions& options)
    : info_(info), options_(options) {}

bool StillStartWatch::add(const rgbd::RgbdFrame& f) {
    if (end_frame_ >= 0) return false;
    const int index = still_;
    if (info_.camera_pose_known) {
        const int skin = skinPixelsInWorkArea(f, info_, options_);
        if (skin > options_.max_skin_pixels) {
            end_frame_ = index;
            end_reason_ = std::to_string(skin) + " skin-coloured pixels in the work area: a hand";
            return false;
        }
    }
    if (first_depth_.empty()) {
        first_depth_ = f.depth_mm.clone();
    } else if (const double changed = changedFraction(first_depth_, f.depth_mm);
               changed > options_.max_changed_fraction) {
        end_frame_ = index;
        end_reason_ = formatFigure(100.0 * changed, "%.1f") + " % of the depth changed from frame 0";
        return false;
    }
    ++still_;
    return true;
}

int chooseReferenceFrame(const rgbd::RecordingReader& reader, const SceneModelOptions& o) {
    rgbd::requireCameraPose(reader.info(), reader.path());  // the work area is a box in W
    const std::string where = reader.path().string();
    const int limit = std::min(reader.frameCount(), o.search_frames);
    const int need = std::max(1, std::min(o.reference_frames, reader.frameCount()));
    int run_start = -1, run = 0;
    cv::Mat previous;
    for (int i = 0; i < limit; ++i) {
        const rgbd::RgbdFrame f = reader.readFrame(i);
        const bool quiet = skinPixelsInWorkArea(f, reader.info(), o) <= o.max_skin_pixels;
        const bool stable = previous.empty() || changedFraction(previous, f.depth_mm) <= o.max_changed_fraction;
        if (quiet && (stable || run == 0)) {
            if (run == 0) run_start = i;
            ++run;
        } else {
            run = quiet ? 1 : 0;
            run_start = quiet ? i : -1;
        }
        if (run >= need) return run_start;
        previous = f.depth_mm;
    }
    throw InputError(where + ": no reference frame: no " + std::to_string(need) +
                     " consecutive stable frames without a hand in the work area among the first " +
                     std::to_string(limit) + " (name one with --reference)");
}

SceneModel buildSceneModel(const rgbd::RecordingReader& reader, int reference_frame, const SceneModelOptions& o) {
    rgbd::requireCameraPose(reader.info(), reader.path());
    const std::string where = reader.path().string();
    if (reference_frame < 0 || reference_frame >= reader.frameCount())
        throw InputError(where + ": reference frame " + std::to_string(reference_frame) + " is outside 0.." +
                         std::to_string(reader.frameCount() - 1));
    std::vector<rgbd::RgbdFrame> frames;
    const int end = std::min(reader.frameCount(), reference_frame + std::max(1, o.reference_frames));
    for (int i = reference_frame; i < end; ++i) frames.push_back(reader.readFrame(i));
    return buildSceneModel(frames, reader.info(), o, where);
}

SceneModel buildSceneModel(const std::vector<rgbd::RgbdFrame>& frames, const rgbd::RecordingInfo& info,
                           const SceneModelOptions& o, const std::string& where_recording) {
    if (frames.empty()) throw InputError(where_recording + ": no reference frame given");
    checkRecordingGeometry(info, where_recording);
    const std::string where = where_recording + ", reference frame " + std::to_string(frames.front().index);
    const auto& K = info.intrinsics;
    for (const auto& f : frames)
        if (f.depth_mm.type() != CV_16UC1 || f.depth_mm.cols != K.width || f.depth_mm.rows != K.height)
            throw InputError(where_recording + ", frame " + std::to_string(f.index) +
                             ": depth must be 16-bit, of the intrinsics' size");
    SceneModel m;
    m.info = info;
    m.reference_frame = frames.front().index;
    m.reference_frame_count = static_cast<int>(frames.size());

    // Per-pixel median of the valid readings (none when fewer than half are valid).
    m.reference_depth_mm = cv::Mat::zeros(K.height, K.width, CV_16UC1);
    std::vector<std::uint16_t> values;
    int any_valid = 0;
    for (int v = 0; v < K.height; ++v)
        for (int u = 0; u < K.width; ++u) {
            values.clear();
            for (const auto& f : frames)
                if (const auto d = f.depth_mm.at<std::uint16_t>(v, u)) values.push_back(d);
            if (values.empty() || 2 * values.size() < frames.size()) continue;
            std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
            m.reference_depth_mm.at<std::uint16_t>(v, u) = values[values.size() / 2];
            ++any_valid;
        }
    if (any_valid == 0) throw InputError(where + ": the depth image holds no valid reading");

    // The noise-aware limit of "in front of the reference" (the median of n frames is less noisy).
    m.front_limit_mm = cv::Mat::zeros(K.height, K.width, CV_16UC1);
    for (int v = 0; v < K.height; ++v)
        for (int u = 0; u < K.width; ++u) {
            const auto d = m.reference_depth_mm.at<std::uint16_t>(v, u);
            if (!d) continue;
            const double z = info.depth_unit_m * d;
            const double thr = depthChangeThreshold(z, o.change_k_sigma, o.change_margin_m);
            m.front_limit_mm.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(
                std::max(1.0, std::floor((z - thr) / info.depth_unit_m)));
        }

    m.reference_skin = cv::Mat::zeros(K.height, K.width, CV_8UC1);
    for (const auto& f : frames) {
        if (f.color.type() != CV_8UC3 || f.color.size() != m.reference_skin.size()) continue;
        if (m.reference_color.empty()) m.reference_color = f.color.clone();
        m.reference_skin |= skinMask(f.color, o.skin);
    }
    cv::dilate(m.reference_skin, m.reference_skin, cv::Mat());

    const rgbd::OrganizedCloud cloud_W = rgbd::depthToCloudW(m.reference_depth_mm, K, info.depth_unit_m, info.X_WC);
    const SceneSegmentation seg = segmentScene(cloud_W.points, sceneSegmentOptions(info, o), where);
    m.table_W = seg.plane;
    m.table_inliers = seg.plane_inliers;
    m.work_area_points = seg.cropped_points;
    m.objects = seg.objects;
    if (m.objects.empty())
        throw InputError(where + ": no object stands on the table inside the work area (" +
                         std::to_string(seg.plane_inliers) + " table points found)");
    m.object_min_W = Eigen::Vector3d::Constant(1e30);
    m.object_max_W = Eigen::Vector3d::Constant(-1e30);
    for (size_t i = 0; i < seg.labels.size(); ++i) {
        if (seg.labels[i] <= kLabelTable) continue;
        m.object_pixels.push_back(static_cast<int>(i));
        m.object_points_W.push_back(smoothedPointW(m, static_cast<int>(i), o));
        m.object_min_W = m.object_min_W.cwiseMin(cloud_W.points[i].cast<double>());
        m.object_max_W = m.object_max_W.cwiseMax(cloud_W.points[i].cast<double>());
    }
    fillHiddenUnderObject(m, o.hidden_step_m);
    findLowSurface(m, cloud_W, seg.labels, o);
    return m;
}

}  // namespace grasp::perception
