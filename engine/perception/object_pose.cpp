#include "perception/object_pose.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "core/json_fields.h"

namespace fs = std::filesystem;

namespace grasp::perception {
namespace {

constexpr const char* kObjectFormat = "grasp-studio-object";
constexpr int kObjectVersion = 1;
constexpr int kDictionarySize = 50;  // DICT_4X4_50
constexpr double kPi = 3.14159265358979323846;

double deg(double rad) { return rad * 180.0 / kPi; }

std::string frameRange(const std::vector<rgbd::RgbdFrame>& frames) {
    if (frames.empty()) return "no frames";
    if (frames.size() == 1) return "frame " + std::to_string(frames.front().index);
    return "frames " + std::to_string(frames.front().index) + ".." + std::to_string(frames.back().index);
}

std::string idList(const std::set<int>& ids) {
    std::ostringstream s;
    bool first = true;
    for (int id : ids) {
        s << (first ? "" : ", ") << id;
        first = false;
    }
    return s.str();
}

// Intersection of the diagonals TL-BR and TR-BL: the image of the square's centre (a projective
// invariant, unlike the mean of the corners).
Eigen::Vector2d diagonalCentre(const std::vector<Eigen::Vector2d>& c) {
    const Eigen::Vector3d l1 = Eigen::Vector3d(c[0].x(), c[0].y(), 1).cross(Eigen::Vector3d(c[2].x(), c[2].y(), 1));
    const Eigen::Vector3d l2 = Eigen::Vector3d(c[1].x(), c[1].y(), 1).cross(Eigen::Vector3d(c[3].x(), c[3].y(), 1));
    const Eigen::Vector3d p = l1.cross(l2);
    if (std::abs(p.z()) < 1e-12) return 0.25 * (c[0] + c[1] + c[2] + c[3]);
    return p.head<2>() / p.z();
}

struct PlaneFit {
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, towards the camera
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    int points = 0;
    double rms_m = 0.0;
};

// Least-squares plane (PCA) with two rounds of rejecting points far from it.
std::optional<PlaneFit> fitPlane(std::vector<Eigen::Vector3d> pts, int min_points) {
    PlaneFit fit;
    for (int round = 0; round < 3; ++round) {
        if (static_cast<int>(pts.size()) < min_points) return std::nullopt;
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (const auto& p : pts) mean += p;
        mean /= static_cast<double>(pts.size());
        Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
        for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
        Eigen::Vector3d n = eig.eigenvectors().col(0);
        if (n.dot(mean) > 0) n = -n;  // towards the camera at the origin of C
        double sum = 0;
        for (const auto& p : pts) sum += std::pow(n.dot(p - mean), 2);
        fit.normal = n;
        fit.point = mean;
        fit.points = static_cast<int>(pts.size());
        fit.rms_m = std::sqrt(sum / static_cast<double>(pts.size()));
        if (round == 2) break;
        const double limit = std::max(2.5 * fit.rms_m, 0.0015);
        std::vector<Eigen::Vector3d> kept;
        kept.reserve(pts.size());
        for (const auto& p : pts)
            if (std::abs(n.dot(p - mean)) <= limit) kept.push_back(p);
        if (kept.size() == pts.size()) break;
        pts.swap(kept);
    }
    return fit;
}

// The depth points inside the marker (the quad shrunk about its centre), each pixel's depth averaged
// over the frames that have a reading there; in C, metres.
std::vector<Eigen::Vector3d> markerDepthPoints(const std::vector<const rgbd::RgbdFrame*>& frames,
                                               const std::vector<Eigen::Vector2d>& corners, double inner_fraction,
                                               const rgbd::RecordingInfo& info) {
    const Eigen::Vector2d centre = diagonalCentre(corners);
    std::vector<cv::Point> poly;
    for (const auto& c : corners) {
        const Eigen::Vector2d q = centre + inner_fraction * (c - centre);
        poly.emplace_back(static_cast<int>(std::lround(q.x())), static_cast<int>(std::lround(q.y())));
    }
    const cv::Mat& d0 = frames.front()->depth_mm;
    cv::Mat mask = cv::Mat::zeros(d0.size(), CV_8UC1);
    cv::fillConvexPoly(mask, poly, cv::Scalar(255));
    std::vector<Eigen::Vector3d> pts;
    for (int v = 0; v < mask.rows; ++v)
        for (int u = 0; u < mask.cols; ++u) {
            if (!mask.at<std::uint8_t>(v, u)) continue;
            double sum = 0;
            int n = 0;
            for (const auto* f : frames) {
                const auto d = f->depth_mm.at<std::uint16_t>(v, u);
                if (d) sum += d, ++n;
            }
            if (!n) continue;
            pts.push_back(info.intrinsics.backProject(u, v, sum / n * info.depth_unit_m));
        }
    return pts;
}

Eigen::Matrix3d rotZ(double yaw) { return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// The rotation about z_W nearest (Frobenius) to R: its yaw.
double nearestYaw(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0) - R(0, 1), R(0, 0) + R(1, 1)); }

double reprojectionRms(const Eigen::Isometry3d& X_CM, double size_m, const std::vector<Eigen::Vector2d>& corners,
                       const rgbd::PinholeIntrinsics& K) {
    const double h = 0.5 * size_m;
    const Eigen::Vector3d p_M[4] = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
    double sum = 0;
    for (int i = 0; i < 4; ++i) sum += (K.project(X_CM * p_M[i]) - corners[i]).squaredNorm();
    return std::sqrt(sum / 4.0);
}

}  // namespace

std::vector<MarkerObject> loadMarkerCatalogue(const fs::path& objects_dir) {
    const fs::path dir = objects_dir.empty() ? objectAssetsDir() : objects_dir;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw InputError(dir.string() + ": no such folder of object assets");
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    std::vector<MarkerObject> out;
    std::map<int, std::string> by_id;
    for (const fs::path& file : files) {
        const nlohmann::json doc = readJsonFile(file);
        const JsonReader r(doc, file.string());
        r.expectFormat(kObjectFormat, kObjectVersion);
        MarkerObject m;
        m.object = r.string("name");
        if (m.object.empty()) r.fail("name", "must not be empty");
        const JsonReader marker = r.child("marker");
        if (marker.string("dictionary") != "DICT_4X4_50")
            marker.fail("dictionary", "is \"" + marker.string("dictionary") + "\"; only \"DICT_4X4_50\" is supported");
        m.marker_id = marker.integer("id");
        if (m.marker_id < 0 || m.marker_id >= kDictionarySize)
            marker.fail("id", "is " + std::to_string(m.marker_id) + "; DICT_4X4_50 has ids 0..49");
        m.size_m = marker.number("size_m");
        if (!(m.size_m > 0.0 && m.size_m < 1.0)) marker.fail("size_m", "must be in (0, 1) metres");
        m.X_OM = marker.pose("X_OM");
        if (const auto it = by_id.find(m.marker_id); it != by_id.end())
            marker.fail("id", std::to_string(m.marker_id) + " is also the marker of '" + it->second + "'");
        by_id[m.marker_id] = m.object;
        out.push_back(std::move(m));
    }
    if (out.empty()) throw InputError(dir.string() + ": holds no object asset (*.json)");
    return out;
}

std::vector<MarkerDetection> detectMarkers(const cv::Mat& image) {
    cv::Mat grey;
    if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
    else grey = image;
    static const cv::Ptr<cv::aruco::Dictionary> dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
    cv::Ptr<cv::aruco::DetectorParameters> params = cv::aruco::DetectorParameters::create();
    params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
    params->cornerRefinementWinSize = 4;
    params->cornerRefinementMaxIterations = 50;
    params->cornerRefinementMinAccuracy = 0.01;
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(grey, dictionary, corners, ids, params);
    std::vector<MarkerDetection> out;
    for (size_t i = 0; i < ids.size(); ++i) {
        MarkerDetection d;
        d.id = ids[i];
        for (const auto& c : corners[i]) d.corners_px.emplace_back(c.x, c.y);
        out.push_back(std::move(d));
    }
    return out;
}

Eigen::Isometry3d markerPoseFromCorners(const std::vector<Eigen::Vector2d>& corners_px, double size_m,
                                        const rgbd::PinholeIntrinsics& K) {
    assert(corners_px.size() == 4);
    const float h = static_cast<float>(0.5 * size_m);
    const std::vector<cv::Point3f> object = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
    std::vector<cv::Point2f> image;
    for (const auto& c : corners_px) image.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
    const cv::Matx33d camera(K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
    cv::Vec3d rvec, tvec;
    cv::solvePnP(object, image, camera, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_IPPE_SQUARE);
    cv::Matx33d R;
    cv::Rodrigues(rvec, R);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) X.linear()(i, j) = R(i, j);
        X.translation()(i) = tvec[i];
    }
    return X;
}

namespace {

// The catalogue's markers by id: all, or only the requested object's. Throws InputError for an
// object the catalogue does not hold.
std::map<int, const MarkerObject*> knownMarkers(const std::vector<MarkerObject>& catalogue,
                                                const ObjectPoseOptions& options) {
    std::map<int, const MarkerObject*> known;
    for (const auto& m : catalogue)
        if (options.object.empty() || m.object == options.object) known[m.marker_id] = &m;
    if (!options.object.empty() && known.empty()) {
        std::ostringstream s;
        for (const auto& m : catalogue) s << " " << m.object;
        throw InputError("unknown object '" + options.object + "' (the catalogue has:" + s.str() + ")");
    }
    return known;
}

// Detections of known markers, per id: (frame position in `frames`, corners); and the ids seen
// that are not known.
using MarkerSightings = std::map<int, std::vector<std::pair<size_t, std::vector<Eigen::Vector2d>>>>;
struct Detections {
    MarkerSightings seen;
    std::set<int> unknown_ids;
};

Detections detectKnownMarkers(const std::vector<rgbd::RgbdFrame>& frames,
                              const std::map<int, const MarkerObject*>& known) {
    Detections out;
    for (size_t i = 0; i < frames.size(); ++i)
        for (auto& d : detectMarkers(frames[i].color)) {
            if (known.count(d.id)) out.seen[d.id].emplace_back(i, std::move(d.corners_px));
            else out.unknown_ids.insert(d.id);
        }
    return out;
}

// Why no known marker was seen, naming the markers looked for and the others that were seen.
std::string noMarkerReason(const std::map<int, const MarkerObject*>& known, const std::set<int>& unknown_ids,
                           const std::vector<MarkerObject>& catalogue, const std::vector<rgbd::RgbdFrame>& frames,
                           const ObjectPoseOptions& options) {
    std::set<int> ids;
    for (const auto& [id, m] : known) ids.insert(id);
    std::string reason = "no marker of " +
                         (options.object.empty() ? std::string("a known object") : "'" + options.object + "'") +
                         " (DICT_4X4_50 id " + idList(ids) + ") seen in " + frameRange(frames);
    std::set<int> others, strangers;
    for (int id : unknown_ids) {
        const auto it = std::find_if(catalogue.begin(), catalogue.end(),
                                     [&](const MarkerObject& m) { return m.marker_id == id; });
        (it == catalogue.end() ? strangers : others).insert(id);
    }
    if (!others.empty()) reason += "; saw the marker of another object (id " + idList(others) + ")";
    if (!strangers.empty()) reason += "; saw only id " + idList(strangers) + ", which no object carries";
    return reason;
}

// The area of a quadrilateral (shoelace), px^2.
double quadArea(const std::vector<Eigen::Vector2d>& c) {
    double a = 0;
    for (int i = 0; i < 4; ++i) a += c[i].x() * c[(i + 1) % 4].y() - c[(i + 1) % 4].x() * c[i].y();
    return std::abs(0.5 * a);
}

// The marker seen in most frames (the largest on ties: the nearest, best measured).
int mostSeenMarker(const MarkerSightings& seen) {
    int best = -1;
    for (const auto& [id, list] : seen)
        if (best < 0 || list.size() > seen.at(best).size() ||
            (list.size() == seen.at(best).size() &&
             quadArea(list.front().second) > quadArea(seen.at(best).front().second)))
            best = id;
    return best;
}

// Median corners, then the mean of the frames that agree with it: into pose's corners and frames.
// Returns the frames used (none where every frame disagrees with the median).
std::vector<const rgbd::RgbdFrame*> averageAgreeingCorners(
    const std::vector<std::pair<size_t, std::vector<Eigen::Vector2d>>>& list,
    const std::vector<rgbd::RgbdFrame>& frames, const ObjectPoseOptions& options, ObjectPose& pose) {
    std::vector<Eigen::Vector2d> median(4);
    for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 2; ++k) {
            std::vector<double> v;
            for (const auto& [i, corners] : list) v.push_back(corners[c](k));
            std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
            median[c](k) = v[v.size() / 2];
        }
    pose.corners_px.assign(4, Eigen::Vector2d::Zero());
    std::vector<const rgbd::RgbdFrame*> used;
    for (const auto& [i, corners] : list) {
        double worst = 0;
        for (int c = 0; c < 4; ++c) worst = std::max(worst, (corners[c] - median[c]).norm());
        if (worst > options.corner_outlier_px) continue;
        for (int c = 0; c < 4; ++c) pose.corners_px[c] += corners[c];
        used.push_back(&frames[i]);
        pose.frames.push_back(frames[i].index);
    }
    if (used.empty()) return used;
    for (auto& c : pose.corners_px) c /= static_cast<double>(used.size());
    pose.frames_used = static_cast<int>(used.size());
    return used;
}

// The marker's plane from the depth inside it: where it agrees with the corners' pose, it sets
// the pose's normal and centre (X_CM, in C).
void refineByDepth(const std::vector<const rgbd::RgbdFrame*>& used, const rgbd::RecordingInfo& info,
                   const ObjectPoseOptions& options, Eigen::Isometry3d& X_CM, ObjectPose& pose) {
    const rgbd::PinholeIntrinsics& K = info.intrinsics;
    const auto fit = fitPlane(markerDepthPoints(used, pose.corners_px, options.depth_inner_fraction, info),
                              options.min_depth_points);
    if (!fit) return;
    const Eigen::Vector2d c = diagonalCentre(pose.corners_px);
    const Eigen::Vector3d ray = K.backProject(c.x(), c.y(), 1.0);
    const double denom = fit->normal.dot(ray);
    const Eigen::Vector3d z_pnp = X_CM.linear().col(2);
    if (std::abs(denom) > 1e-6 && fit->normal.dot(z_pnp) > std::cos(25.0 * kPi / 180.0)) {
        const Eigen::Vector3d p_centre = ray * (fit->normal.dot(fit->point) / denom);
        const double correction = (p_centre - X_CM.translation()).norm();
        if (correction <= options.depth_max_correction_m) {
            X_CM.linear() = Eigen::Quaterniond::FromTwoVectors(z_pnp, fit->normal).toRotationMatrix() * X_CM.linear();
            X_CM.translation() = p_centre;
            pose.depth_refined = true;
            pose.depth_correction_m = correction;
        }
    }
    pose.depth_points = fit->points;
    pose.depth_residual_mm = fit->rms_m * 1000.0;
}

// The marker's and the object's poses in W from the marker's in C, the object's made upright
// where it stands within the tolerance, its yaw, tilt and reprojection error.
void setWorldPoses(const MarkerObject& object, const rgbd::RecordingInfo& info, const ObjectPoseOptions& options,
                   const Eigen::Isometry3d& X_CM, ObjectPose& pose) {
    pose.X_WM = info.X_WC * X_CM;
    const Eigen::Vector3d z_MW = pose.X_WM.linear().col(2);
    pose.tilt_deg = deg(std::acos(std::clamp(z_MW.z(), -1.0, 1.0)));
    // z_O in W as measured: for markers lying on the object (X_OM's z along z_O) this is z_MW.
    const Eigen::Matrix3d R_WO = pose.X_WM.linear() * object.X_OM.linear().transpose();
    const double tilt_O = deg(std::acos(std::clamp(R_WO(2, 2), -1.0, 1.0)));
    if (options.upright_tolerance_deg > 0 && tilt_O <= options.upright_tolerance_deg) {
        pose.upright = true;
        pose.X_WO.linear() = rotZ(nearestYaw(R_WO));
        pose.X_WO.translation() = pose.X_WM.translation() - pose.X_WO.linear() * object.X_OM.translation();
    } else {
        pose.X_WO = pose.X_WM * object.X_OM.inverse();
    }
    const Eigen::Vector3d x_O = pose.X_WO.linear().col(0);
    pose.yaw_deg = deg(std::atan2(x_O.y(), x_O.x()));
    const Eigen::Isometry3d X_CM_final = info.X_WC.inverse() * pose.X_WO * object.X_OM;
    pose.reprojection_px = reprojectionRms(X_CM_final, object.size_m, pose.corners_px, info.intrinsics);
}

}  // namespace

Outcome<ObjectPose> estimateObjectPose(const std::vector<rgbd::RgbdFrame>& frames, const rgbd::RecordingInfo& info,
                                       const std::vector<MarkerObject>& catalogue, const ObjectPoseOptions& options) {
    auto none = [](const std::string& reason) { return Outcome<ObjectPose>::none(reason); };
    const std::map<int, const MarkerObject*> known = knownMarkers(catalogue, options);
    const Detections detections = detectKnownMarkers(frames, known);
    if (detections.seen.empty()) return none(noMarkerReason(known, detections.unknown_ids, catalogue, frames, options));
    const int best = mostSeenMarker(detections.seen);
    const MarkerObject& object = *known.at(best);

    ObjectPose pose;
    pose.object = object.object;
    pose.marker_id = best;
    const std::vector<const rgbd::RgbdFrame*> used = averageAgreeingCorners(detections.seen.at(best), frames, options,
                                                                            pose);
    if (used.empty()) return none("the marker of '" + object.object + "' moves between " + frameRange(frames));

    Eigen::Isometry3d X_CM = markerPoseFromCorners(pose.corners_px, object.size_m, info.intrinsics);
    if (options.use_depth) refineByDepth(used, info, options, X_CM, pose);
    setWorldPoses(object, info, options, X_CM, pose);
    return pose;
}

Outcome<ObjectPose> findObjectPose(const fs::path& recording, const ObjectPoseOptions& options) {
    return findObjectPose(rgbd::RecordingReader(recording), options);
}

Outcome<ObjectPose> findObjectPose(const rgbd::RecordingReader& reader, const ObjectPoseOptions& options) {
    const fs::path& recording = reader.path();
    rgbd::requireCameraPose(reader.info(), recording);
    if (options.max_frames < 1) throw InputError("object pose: max_frames must be at least 1");
    if (options.first_frame < 0 || options.first_frame >= reader.frameCount())
        throw InputError(recording.string() + ": first frame " + std::to_string(options.first_frame) +
                         " is outside the recording (0.." + std::to_string(reader.frameCount() - 1) + ")");
    const auto catalogue = loadMarkerCatalogue(options.objects_dir);
    std::vector<rgbd::RgbdFrame> frames;
    const int end = std::min(reader.frameCount(), options.first_frame + options.max_frames);
    for (int i = options.first_frame; i < end; ++i) frames.push_back(reader.readFrame(i));
    Outcome<ObjectPose> pose = estimateObjectPose(frames, reader.info(), catalogue, options);
    if (!pose) return Outcome<ObjectPose>::none(recording.string() + ": " + pose.reason());
    return pose;
}

nlohmann::json objectPoseToJson(const ObjectPose& pose) {
    nlohmann::json corners = nlohmann::json::array();
    for (const auto& c : pose.corners_px) corners.push_back({c.x(), c.y()});
    return {
        {"format", "grasp-studio-object-pose"},
        {"version", 1},
        {"object", pose.object},
        {"marker_id", pose.marker_id},
        {"X_WO", poseToJson(pose.X_WO)},
        {"X_WM", poseToJson(pose.X_WM)},
        {"yaw_deg", pose.yaw_deg},
        {"tilt_deg", pose.tilt_deg},
        {"upright", pose.upright},
        {"frames_used", pose.frames_used},
        {"frames", pose.frames},
        {"reprojection_px", pose.reprojection_px},
        {"depth",
         {{"refined", pose.depth_refined},
          {"points", pose.depth_points},
          {"residual_mm", pose.depth_residual_mm},
          {"correction_m", pose.depth_correction_m}}},
        {"corners_px", corners},
    };
}

}  // namespace grasp::perception
