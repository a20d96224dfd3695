#include "perception/camera_calibration.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/format.h"
#include "core/json_fields.h"
#include "perception/kinect_noise.h"
#include "perception/object_pose.h"

namespace fs = std::filesystem;

namespace grasp::perception {

namespace {

constexpr const char* kBoardFormat = "grasp-studio-board";
constexpr int kBoardVersion = 1;
constexpr const char* kCalibrationFormat = "grasp-studio-calibration";
constexpr int kCalibrationVersion = 1;
constexpr double kDeg = M_PI / 180.0;

std::string idList(const std::vector<int>& ids) {
    std::string s;
    for (int id : ids) s += (s.empty() ? "" : ", ") + std::to_string(id);
    return s;
}

// The black square's corners in M, OpenCV's detection order (TL, TR, BR, BL).
std::array<Eigen::Vector3d, 4> cornersInMarker(double size_m) {
    const double h = 0.5 * size_m;
    return {Eigen::Vector3d(-h, h, 0), Eigen::Vector3d(h, h, 0), Eigen::Vector3d(h, -h, 0), Eigen::Vector3d(-h, -h, 0)};
}

// What the frames show of the board: each seen marker's corners averaged over the frames that see it.
struct BoardSighting {
    std::map<int, std::vector<Eigen::Vector2d>> corners;  // by board id
    std::set<int> strangers;                              // ids seen that the board lacks
};

BoardSighting sightBoard(const std::vector<rgbd::RgbdFrame>& frames, const std::map<int, const BoardMarker*>& board) {
    std::map<int, std::pair<std::vector<Eigen::Vector2d>, int>> sums;
    BoardSighting out;
    for (const rgbd::RgbdFrame& f : frames)
        for (const MarkerDetection& d : detectMarkers(f.color)) {
            if (!board.count(d.id)) {
                out.strangers.insert(d.id);
                continue;
            }
            // A marker cut by the image's edge gets corners pulled along the edge.
            const double margin = 4.0;
            const bool clipped = std::any_of(d.corners_px.begin(), d.corners_px.end(), [&](const Eigen::Vector2d& c) {
                return c.x() < margin || c.y() < margin || c.x() > f.color.cols - 1 - margin ||
                       c.y() > f.color.rows - 1 - margin;
            });
            if (clipped) continue;
            auto& [sum, n] = sums[d.id];
            if (sum.empty()) sum.assign(4, Eigen::Vector2d::Zero());
            for (int k = 0; k < 4; ++k) sum[k] += d.corners_px[k];
            ++n;
        }
    for (auto& [id, sum_n] : sums) {
        for (auto& c : sum_n.first) c /= sum_n.second;
        out.corners[id] = sum_n.first;
    }
    return out;
}

// One depth reading inside a marker, averaged over the frames that read it, with its marker's plane.
struct PlanePoint {
    Eigen::Vector3d p_C;
    Eigen::Vector3d normal_W;
    double offset_W = 0.0;  // the plane n . p + d = 0 in W
    double sigma_m = 0.0;
};

std::vector<PlanePoint> depthInsideMarkers(const std::vector<rgbd::RgbdFrame>& frames, const rgbd::PinholeIntrinsics& K,
                                           const BoardSighting& seen, const std::map<int, const BoardMarker*>& board,
                                           int border_px) {
    std::vector<PlanePoint> points;
    for (const auto& [id, corners] : seen.corners) {
        const BoardMarker& m = *board.at(id);
        // The black square shrunk towards its centre by the border: no mixed pixel at its edges.
        Eigen::Vector2d centre = Eigen::Vector2d::Zero();
        for (const auto& c : corners) centre += 0.25 * c;
        std::vector<cv::Point> polygon;
        for (const auto& c : corners) {
            const Eigen::Vector2d towards = centre - c;
            const Eigen::Vector2d p = c + towards.normalized() * std::min(towards.norm(), border_px * std::sqrt(2.0));
            polygon.emplace_back(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
        }
        cv::Mat mask(K.height, K.width, CV_8UC1, cv::Scalar(0));
        cv::fillConvexPoly(mask, polygon, cv::Scalar(255));
        const Eigen::Vector3d n = m.X_WM.linear().col(2);
        const double d = -n.dot(m.X_WM.translation());
        for (int v = 0; v < mask.rows; ++v)
            for (int u = 0; u < mask.cols; ++u) {
                if (!mask.at<std::uint8_t>(v, u)) continue;
                double sum = 0.0;
                int read = 0;
                for (const rgbd::RgbdFrame& f : frames)
                    if (const std::uint16_t z = f.depth_mm.at<std::uint16_t>(v, u)) sum += z, ++read;
                if (read == 0) continue;
                const double z = 0.001 * sum / read;
                points.push_back({K.backProject(u, v, z), n, d, kinectSigmaZ(z) / std::sqrt(double(read))});
            }
    }
    return points;
}

struct CornerPoint {
    Eigen::Vector3d P_W;
    Eigen::Vector2d px;
    int marker = -1;
};

// X_WC * exp(delta): delta's translation and rotation vector in C.
Eigen::Isometry3d perturbed(const Eigen::Isometry3d& X_WC, const Eigen::Matrix<double, 6, 1>& delta) {
    Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
    step.translation() = delta.head<3>();
    const double angle = delta.tail<3>().norm();
    if (angle > 0) step.linear() = Eigen::AngleAxisd(angle, delta.tail<3>() / angle).toRotationMatrix();
    return X_WC * step;
}

// The weighted residuals: each corner's reprojection (two, in corner sigmas) and each depth point's
// distance to its marker's plane (in its own sigmas).
Eigen::VectorXd residuals(const Eigen::Isometry3d& X_WC, const std::vector<CornerPoint>& corners,
                          const std::vector<PlanePoint>& planes, const rgbd::PinholeIntrinsics& K,
                          double corner_sigma_px) {
    Eigen::VectorXd r(2 * corners.size() + planes.size());
    const Eigen::Isometry3d X_CW = X_WC.inverse();
    for (size_t i = 0; i < corners.size(); ++i) {
        const Eigen::Vector3d p = X_CW * corners[i].P_W;
        const Eigen::Vector2d e = (p.z() > 1e-6 ? K.project(p) : Eigen::Vector2d(1e6, 1e6)) - corners[i].px;
        r.segment<2>(2 * i) = e / corner_sigma_px;
    }
    for (size_t i = 0; i < planes.size(); ++i) {
        const PlanePoint& q = planes[i];
        r[2 * corners.size() + i] = (q.normal_W.dot(X_WC * q.p_C) + q.offset_W) / q.sigma_m;
    }
    return r;
}

Eigen::Isometry3d leastSquares(Eigen::Isometry3d X_WC, const std::vector<CornerPoint>& corners,
                               const std::vector<PlanePoint>& planes, const rgbd::PinholeIntrinsics& K,
                               double corner_sigma_px) {
    for (int iteration = 0; iteration < 30; ++iteration) {
        const Eigen::VectorXd r = residuals(X_WC, corners, planes, K, corner_sigma_px);
        Eigen::MatrixXd J(r.size(), 6);
        for (int k = 0; k < 6; ++k) {
            Eigen::Matrix<double, 6, 1> step = Eigen::Matrix<double, 6, 1>::Zero();
            step[k] = 1e-7;
            J.col(k) = (residuals(perturbed(X_WC, step), corners, planes, K, corner_sigma_px) - r) / 1e-7;
        }
        const Eigen::Matrix<double, 6, 1> delta = (J.transpose() * J).ldlt().solve(-J.transpose() * r);
        X_WC = perturbed(X_WC, delta);
        if (delta.norm() < 1e-10) break;
    }
    return X_WC;
}

double cornerRmsPx(const Eigen::Isometry3d& X_WC, const std::vector<CornerPoint>& corners,
                   const rgbd::PinholeIntrinsics& K) {
    const Eigen::VectorXd r = residuals(X_WC, corners, {}, K, 1.0);
    return std::sqrt(r.squaredNorm() / double(corners.size()));
}

// A start for the fit: of the poses each seen marker gives alone (IPPE for a square), the one whose
// projection fits all the board's corners best.
Eigen::Isometry3d startingPose(const BoardSighting& seen, const std::map<int, const BoardMarker*>& board,
                               const std::vector<CornerPoint>& corners, const rgbd::PinholeIntrinsics& K) {
    Eigen::Isometry3d best = Eigen::Isometry3d::Identity();
    double best_rms = 1e300;
    for (const auto& [id, px] : seen.corners) {
        const BoardMarker& m = *board.at(id);
        const Eigen::Isometry3d X_WC = m.X_WM * markerPoseFromCorners(px, m.size_m, K).inverse();
        const double rms = cornerRmsPx(X_WC, corners, K);
        if (rms < best_rms) best_rms = rms, best = X_WC;
    }
    return best;
}

}  // namespace

CalibrationBoard loadCalibrationBoard(const fs::path& file) {
    const nlohmann::json doc = readJsonFile(file);
    const JsonReader r(doc, file.string());
    r.expectFormat(kBoardFormat, kBoardVersion);
    CalibrationBoard board;
    board.name = r.has("name") ? r.string("name") : file.stem().string();
    const nlohmann::json& markers = r.field("markers");
    if (!markers.is_array() || markers.empty()) r.fail("markers", "must be a non-empty array");
    std::set<int> ids;
    for (size_t i = 0; i < markers.size(); ++i) {
        const JsonReader m(markers[i], file.string(), "markers[" + std::to_string(i) + "]");
        BoardMarker b;
        b.id = m.integer("id");
        if (b.id < 0 || b.id > 49) m.fail("id", "is " + std::to_string(b.id) + "; DICT_4X4_50 has ids 0..49");
        if (!ids.insert(b.id).second) m.fail("id", std::to_string(b.id) + " is on the board twice");
        b.size_m = m.number("size_m");
        if (!(b.size_m > 0.0 && b.size_m < 1.0)) m.fail("size_m", "must be in (0, 1) metres");
        b.X_WM = m.pose("X_WM");
        board.markers.push_back(b);
    }
    return board;
}

nlohmann::json calibrationBoardToJson(const CalibrationBoard& board) {
    nlohmann::json markers = nlohmann::json::array();
    for (const BoardMarker& m : board.markers)
        markers.push_back({{"id", m.id}, {"size_m", m.size_m}, {"X_WM", poseToJson(m.X_WM)}});
    return {{"format", kBoardFormat}, {"version", kBoardVersion}, {"name", board.name}, {"markers", markers}};
}

CameraCalibration calibrateCamera(const rgbd::RecordingReader& recording, const CalibrationBoard& board,
                                  const CalibrationOptions& o) {
    const std::string where = recording.path().string();
    if (o.first_frame < 0 || o.first_frame >= recording.frameCount())
        throw InputError(where + ": frame " + std::to_string(o.first_frame) + " is outside 0.." +
                         std::to_string(recording.frameCount() - 1));
    std::vector<rgbd::RgbdFrame> frames;
    const int end = std::min(recording.frameCount(), o.first_frame + std::max(1, o.max_frames));
    for (int i = o.first_frame; i < end; ++i) frames.push_back(recording.readFrame(i));
    std::map<int, const BoardMarker*> by_id;
    std::vector<int> board_ids;
    for (const BoardMarker& m : board.markers) by_id[m.id] = &m, board_ids.push_back(m.id);
    BoardSighting seen = sightBoard(frames, by_id);
    const std::string frame_range = "frames " + std::to_string(o.first_frame) + ".." + std::to_string(end - 1);
    if (seen.corners.empty()) {
        std::string reason = where + ": no marker of the board '" + board.name + "' (DICT_4X4_50 id " +
                             idList(board_ids) + ") seen in " + frame_range;
        if (!seen.strangers.empty())
            reason += "; saw id " + idList({seen.strangers.begin(), seen.strangers.end()}) + ", not on the board";
        throw InputError(reason);
    }
    CameraCalibration c;
    c.frames_used = static_cast<int>(frames.size());
    std::vector<CornerPoint> corners;
    for (const BoardMarker& m : board.markers) {
        const auto it = seen.corners.find(m.id);
        if (it == seen.corners.end()) {
            c.markers_missing.push_back(m.id);
            continue;
        }
        c.markers_used.push_back(m.id);
        const auto in_marker = cornersInMarker(m.size_m);
        for (int k = 0; k < 4; ++k) corners.push_back({m.X_WM * in_marker[k], it->second[k], m.id});
    }
    std::sort(c.markers_used.begin(), c.markers_used.end());
    std::sort(c.markers_missing.begin(), c.markers_missing.end());

    const rgbd::PinholeIntrinsics& K = recording.info().intrinsics;
    c.X_WC_corners = leastSquares(startingPose(seen, by_id, corners, K), corners, {}, K, o.corner_sigma_px);
    // A marker whose corners disagree with the others' pose (half hidden, a fold, moved on the table)
    // leaves, one at a time, the worst first.
    while (c.markers_used.size() > 1) {
        std::map<int, double> squared;
        const Eigen::VectorXd r = residuals(c.X_WC_corners, corners, {}, K, 1.0);
        for (size_t i = 0; i < corners.size(); ++i) squared[corners[i].marker] += r.segment<2>(2 * i).squaredNorm() / 4;
        const auto worst = std::max_element(squared.begin(), squared.end(),
                                            [](const auto& a, const auto& b) { return a.second < b.second; });
        if (std::sqrt(worst->second) <= o.max_marker_px) break;
        const int id = worst->first;
        c.markers_rejected.push_back(id);
        c.markers_used.erase(std::find(c.markers_used.begin(), c.markers_used.end(), id));
        corners.erase(
            std::remove_if(corners.begin(), corners.end(), [&](const CornerPoint& p) { return p.marker == id; }),
            corners.end());
        seen.corners.erase(id);
        c.X_WC_corners = leastSquares(startingPose(seen, by_id, corners, K), corners, {}, K, o.corner_sigma_px);
    }
    c.X_WC = c.X_WC_corners;
    if (o.depth_refinement) {
        std::vector<PlanePoint> planes = depthInsideMarkers(frames, K, seen, by_id, o.depth_border_px);
        Eigen::Isometry3d X = leastSquares(c.X_WC, corners, planes, K, o.corner_sigma_px);
        // Readings off the printed face (a finger, a fold, a mixed pixel) leave after the first fit.
        const Eigen::VectorXd r = residuals(X, {}, planes, K, o.corner_sigma_px);
        std::vector<PlanePoint> kept;
        for (size_t i = 0; i < planes.size(); ++i)
            if (std::abs(r[Eigen::Index(i)]) <= o.outlier_sigmas) kept.push_back(planes[i]);
        if (kept.size() >= 3) {
            c.X_WC = leastSquares(X, corners, kept, K, o.corner_sigma_px);
            c.depth_points = static_cast<int>(kept.size());
            double sum = 0.0;
            for (const PlanePoint& q : kept) {
                const double e = q.normal_W.dot(c.X_WC * q.p_C) + q.offset_W;
                sum += e * e;
            }
            c.plane_rms_mm = 1000.0 * std::sqrt(sum / double(kept.size()));
        }
    }
    c.reprojection_px = cornerRmsPx(c.X_WC, corners, K);
    c.depth_shift_mm = 1000.0 * (c.X_WC.translation() - c.X_WC_corners.translation()).norm();
    c.depth_turn_deg = Eigen::AngleAxisd(c.X_WC.linear() * c.X_WC_corners.linear().transpose()).angle() / kDeg;
    if (c.reprojection_px > o.max_reprojection_px)
        throw InputError(where +
                         ": the board's corners fit no camera pose: " + formatFigure(c.reprojection_px, "%.1f") +
                         " px RMS (at most " + formatFigure(o.max_reprojection_px, "%.1f") +
                         "); does the board file give the markers' sizes and poses as printed and laid out?");
    return c;
}

nlohmann::json calibrationToJson(const CameraCalibration& c, const std::string& board_file, bool depth_refined) {
    return {{"format", kCalibrationFormat},
            {"version", kCalibrationVersion},
            {"board", board_file},
            {"X_WC", poseToJson(c.X_WC)},
            {"X_WC_corners", poseToJson(c.X_WC_corners)},
            {"markers_used", c.markers_used},
            {"markers_missing", c.markers_missing},
            {"markers_rejected", c.markers_rejected},
            {"frames_used", c.frames_used},
            {"reprojection_px", c.reprojection_px},
            {"depth",
             {{"refined", depth_refined && c.depth_points > 0},
              {"points", c.depth_points},
              {"plane_rms_mm", c.plane_rms_mm},
              {"shift_mm", c.depth_shift_mm},
              {"turn_deg", c.depth_turn_deg}}}};
}

void writeCalibration(const fs::path& recording, const CameraCalibration& c, const std::string& board_file,
                      bool depth_refined) {
    const fs::path info_file = recording / "recording.json";
    nlohmann::json doc = readJsonFile(info_file);
    doc["X_WC"] = poseToJson(c.X_WC);
    // The account first: a recording.json with the new pose always has its calibration.json.
    writeJsonFileAtomic(recording / "calibration.json", calibrationToJson(c, board_file, depth_refined));
    writeJsonFileAtomic(info_file, doc);
}

}  // namespace grasp::perception
