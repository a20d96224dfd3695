#include "perception/hand_model_approach.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "grasp/grasp_types.h"
#include "perception/scene_model.h"
#include "rgbd/recording.h"
#include "geometry/primitives.h"
#include "handpose/hand_model.h"
#include "handpose/pre_grasp_pose.h"

namespace grasp::perception {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

using Capsules = std::vector<handpose::HandCapsule>;

double capsuleDistance(const Vector3d& p, const handpose::HandCapsule& c, Vector3d* normal = nullptr) {
    return geometry::capsuleDistance(p, c.a, c.b, c.ra, c.rb, normal);
}

// The skin capsules (hand and bare wrist, not the sleeve) of the type's nominal pre-shape at
// `scale`, turned by `turn` about the palm normal, in W up to a translation; the left hand is the
// right one mirrored across its palm's long axis.
Capsules modelCapsules(int human_type, double scale, double turn, bool left) {
    const Matrix3d R_nominal = handpose::handOrientation(human_type);
    handpose::HandShape shape;
    shape.scale = scale;
    shape.left = left;
    handpose::HandPose pose = handpose::preGraspAngles(human_type);
    pose.X_WH.linear() = Eigen::AngleAxisd(turn, R_nominal.col(2)) * R_nominal;
    pose.forearm_dir_W = handpose::forearmDirection(human_type);
    Capsules out = handpose::PosedHand(shape, pose).capsules();
    out.erase(
        std::remove_if(out.begin(), out.end(), [](const auto& c) { return c.part == handpose::HandPart::Sleeve; }),
        out.end());
    return out;
}

// The distance from p to the model's surface, with that surface's normal and part there.
double surfaceDistance(const Vector3d& p, const Capsules& model, Vector3d* normal, handpose::HandPart* part = nullptr) {
    double best = std::numeric_limits<double>::infinity();
    Vector3d n;
    for (const auto& c : model) {
        const double d = capsuleDistance(p, c, normal ? &n : nullptr);
        if (d < best) {
            best = d;
            if (normal) *normal = n;
            if (part) *part = c.part;
        }
    }
    return best;
}

double huber(double r, double k) { return std::abs(r) <= k ? 0.5 * r * r : k * (std::abs(r) - 0.5 * k); }

// The read hand points of the fitted frames, each moved by its frame's centroid offset from their
// mean centroid: the hand arrives rigid (pre-shaped), so one pose fits them all.
struct FitData {
    std::vector<Vector3d> points;
};

struct Fit {
    Vector3d t = Vector3d::Zero();
    double cost = std::numeric_limits<double>::infinity();
    double rms = 0.0;
};

// Translation by Gauss-Newton on Huber-weighted point-to-surface residuals, from `t`.
Fit fitTranslation(const FitData& data, const Capsules& model, Vector3d t, double k) {
    Fit f;
    for (int it = 0; it < 20; ++it) {
        Matrix3d A = Matrix3d::Identity() * 1e-6;
        Vector3d b = Vector3d::Zero();
        for (const auto& p : data.points) {
            Vector3d n;
            const double r = surfaceDistance(p - t, model, &n);
            const double w = std::abs(r) <= k ? 1.0 : k / std::abs(r);
            A += w * n * n.transpose();
            b += w * n * r;
        }
        const Vector3d step = A.ldlt().solve(b);
        t += step;
        if (step.norm() < 1e-5) break;
    }
    f.t = t;
    f.cost = 0.0;
    double sq = 0.0;
    for (const auto& p : data.points) {
        const double r = surfaceDistance(p - t, model, nullptr);
        f.cost += huber(r, k);
        sq += r * r;
    }
    f.rms = data.points.empty() ? 0.0 : std::sqrt(sq / data.points.size());
    return f;
}

Vector3d modelCentre(const Capsules& model) {
    Vector3d sum = Vector3d::Zero();
    for (const auto& c : model) sum += 0.5 * (c.a + c.b);
    return sum / std::max<size_t>(1, model.size());
}

const HandObservation* trackAt(const Observation& o, int frame) {
    for (const auto& h : o.track)
        if (h.frame == frame) return &h;
    return nullptr;
}

// How far the ray o + s d (s >= 0) passes outside capsule c, and the unit direction from the ray
// towards the capsule's axis there (how that gap grows as the capsule moves).
double rayCapsuleGap(const Vector3d& o, const Vector3d& d, const handpose::HandCapsule& c, Vector3d* towards) {
    const Vector3d e = c.b - c.a, w0 = o - c.a;
    const double B = d.dot(e), C = std::max(e.dot(e), 1e-12), D = d.dot(w0), E = e.dot(w0);
    const double den = C - B * B;
    double w = den > 1e-12 ? (E - B * D) / den : 0.0;
    w = std::clamp(w, 0.0, 1.0);
    const double s = std::max(0.0, d.dot(c.a + w * e - o));
    const Vector3d p = o + s * d;
    w = std::clamp(e.dot(p - c.a) / C, 0.0, 1.0);
    const Vector3d g = c.a + w * e - p;
    const double dist = g.norm();
    if (towards) *towards = g / std::max(dist, 1e-9);
    return dist - (c.ra + w * (c.rb - c.ra));
}

double rayModelGap(const Vector3d& o, const Vector3d& d, const Capsules& model, Vector3d* towards) {
    double best = std::numeric_limits<double>::infinity();
    Vector3d u;
    for (const auto& c : model) {
        const double g = rayCapsuleGap(o, d, c, &u);
        if (g < best) {
            best = g;
            *towards = u;
        }
    }
    return best;
}

struct RayHit {
    Vector3d point;
    handpose::HandPart part;
};

// The ray's first hit on the model, by sphere tracing (from 0.2 m: nothing is nearer the head
// camera; to 1 m: the work area ends before).
std::optional<RayHit> firstHit(const Vector3d& o, const Vector3d& d, const Capsules& model) {
    for (double s = 0.2; s < 1.0;) {
        RayHit hit{o + s * d, handpose::HandPart::Palm};
        const double r = surfaceDistance(hit.point, model, nullptr, &hit.part);
        if (r < 3e-4) return hit;
        s += std::max(r, 3e-4);
    }
    return std::nullopt;
}

// A recording and its scene model, built once for the model's fit and its near-range depth.
struct RecordingScene {
    RecordingScene(const rgbd::RecordingReader& recording, int reference_frame, const SceneModelOptions& options)
        : reader(recording), scene(buildSceneModel(reader, reference_frame, options)) {}
    rgbd::RecordingReader reader;  // a copy shares the original's kept frames
    SceneModel scene;
};

// The fit's points, each frame's moved by its centroid offset from their mean centroid.
struct FitFrames {
    FitData data;
    std::vector<std::pair<int, Vector3d>> fitted;  // frame, centroid
    Vector3d mean_centroid = Vector3d::Zero();
};

// The read hand points of the frames just before the final stage, without the mask's outer
// pixels: there the Kinect mixes hand and background depths and the shaded edge joins the
// hand, and the fitted hand came out wider (with 1 pixel off, one box 9's model 9 % too large).
// Nothing with fewer than three such frames.
std::optional<FitFrames> readFitFrames(const RecordingScene& in, const Observation& o,
                                       const HandModelApproachOptions& options) {
    const rgbd::RecordingReader& reader = in.reader;
    const rgbd::RecordingInfo& info = reader.info();
    FrameObserver observer(in.scene, options.observe);
    FitFrames out;
    for (int f = o.final_begin - options.fit_from_before_final; f <= o.final_begin - options.fit_to_before_final; ++f) {
        const HandObservation* h = trackAt(o, f);
        if (f < 0 || !h || !o.reliable(*h)) continue;
        const rgbd::RgbdFrame frame = reader.readFrame(f);
        observer.observe(frame, nullptr, h->near_range_depth_m);
        cv::Mat inner;
        const int kernel = 2 * options.mask_edge_px + 1;
        cv::erode(observer.handMask(), inner, cv::Mat::ones(kernel, kernel, CV_8U));
        std::vector<Vector3d> points;
        for (int v = 0; v < inner.rows; ++v)
            for (int u = 0; u < inner.cols; ++u) {
                const std::uint16_t z = frame.depth_mm.at<std::uint16_t>(v, u);
                if (!inner.at<std::uint8_t>(v, u) || z == 0) continue;
                points.push_back(info.X_WC * info.intrinsics.backProject(u, v, z * info.depth_unit_m));
            }
        if (points.size() < 30) continue;
        out.fitted.push_back({f, h->centroid_W});
        const size_t step = std::max<size_t>(1, points.size() / options.max_points_per_frame);
        for (size_t i = 0; i < points.size(); i += step) out.data.points.push_back(points[i] - h->centroid_W);
    }
    if (out.fitted.size() < 3) return std::nullopt;
    for (const auto& f : out.fitted) out.mean_centroid += f.second;
    out.mean_centroid /= out.fitted.size();
    for (auto& p : out.data.points) p += out.mean_centroid;
    return out;
}

// Turn and scale over the operator's range (15 degrees of wrist jitter, hands 15 % either side),
// then halved steps about the best; the translation is solved for each. Sets m.scale and
// m.turn_rad to the best's, and returns its fit.
Fit fitTurnAndScale(const FitData& data, int human_type, double k, HandModelApproach& m) {
    Fit best;
    Vector3d mean_point = Vector3d::Zero();
    for (const auto& p : data.points) mean_point += p;
    mean_point /= data.points.size();
    // From `start`, or without one from the model's centre on the points' mean.
    auto tryPose = [&](double scale, double turn, bool left, const std::optional<Vector3d>& start) {
        const Capsules model = modelCapsules(human_type, scale, turn, left);
        const Fit f = fitTranslation(data, model, start ? *start : Vector3d(mean_point - modelCentre(model)), k);
        if (f.cost < best.cost) {
            best = f;
            m.scale = scale;
            m.turn_rad = turn;
            m.left = left;
        }
    };
    // Either hand: the operator shows the grasp with whichever is nearer the object, and the one
    // that fits the read points better is the one they used (mirrored, a thumb lies on the other side).
    const double deg = M_PI / 180.0;
    for (bool left : {false, true})
        for (double turn : {-15.0, -7.5, 0.0, 7.5, 15.0})
            for (double scale : {0.88, 1.0, 1.12}) tryPose(scale, turn * deg, left, std::nullopt);
    double turn_step = 3.75 * deg, scale_step = 0.03;
    for (int round = 0; round < 4; ++round, turn_step /= 2, scale_step /= 2) {
        const double s0 = m.scale, r0 = m.turn_rad;
        const Vector3d t0 = best.t;
        for (double ds : {-scale_step, 0.0, scale_step})
            for (double dr : {-turn_step, 0.0, turn_step})
                if (ds != 0.0 || dr != 0.0) tryPose(s0 + ds, r0 + dr, m.left, t0);
    }
    return best;
}

// The model at a frame: moved by that frame's centroid offset. Its distance to the object (the
// seen points and the volume they hide, as the observer measures) and its nearest point.
struct ModelOverTrack {
    ModelOverTrack(const SceneModel& scene, Capsules fitted_model, const Vector3d& fit_t,
                   const Vector3d& fit_mean_centroid)
        : model(std::move(fitted_model)), t(fit_t), mean_centroid(fit_mean_centroid) {
        object.reserve(scene.object_points_W.size() + scene.object_hidden_W.size());
        for (const auto& p : scene.object_points_W) object.push_back(p.cast<double>());
        for (const auto& p : scene.object_hidden_W) object.push_back(p.cast<double>());
    }

    double distanceAt(const Vector3d& centroid, Vector3d* nearest) const {
        const Vector3d shift = t + centroid - mean_centroid;
        double d_best = std::numeric_limits<double>::infinity();
        for (const auto& c : model) {
            handpose::HandCapsule moved = c;
            moved.a += shift;
            moved.b += shift;
            const Vector3d lo = moved.a.cwiseMin(moved.b).array() - std::max(c.ra, c.rb);
            const Vector3d hi = moved.a.cwiseMax(moved.b).array() + std::max(c.ra, c.rb);
            for (const auto& q : object) {
                // Outside the capsule's box by more than the best so far: not nearer.
                const Vector3d out = (lo - q).cwiseMax(q - hi).cwiseMax(0.0);
                if (out.squaredNorm() >= d_best * d_best && d_best > 0) continue;
                Vector3d n;
                const double d = capsuleDistance(q, moved, &n);
                if (d < d_best) {
                    d_best = d;
                    if (nearest) *nearest = q - d * n;
                }
            }
        }
        return d_best;
    }

    Capsules model;
    std::vector<Vector3d> object;
    Vector3d t;              // the fit's translation at the mean centroid
    Vector3d mean_centroid;  // of the fitted frames
};

// What the model measures at rest, over the final stage's first frames (the hand has arrived,
// its fingers closing; a grasping hand touches the object): its offset, as the distance rule's.
// Fills m's distances, resting distance and approach end frame; returns the model's nearest point
// to the object at that frame (zero where there is none).
Vector3d measureOverTrack(const ModelOverTrack& at, const Observation& o, const HandModelApproachOptions& options,
                          HandModelApproach& m) {
    std::vector<double> resting;
    Vector3d nearest_at_end = Vector3d::Zero();
    for (const auto& h : o.track) {
        const double d = at.distanceAt(h.centroid_W, nullptr);
        m.distances_m.push_back({h.frame, d});
        if (h.frame >= o.final_begin && h.frame < o.final_begin + options.resting_frames) resting.push_back(d);
    }
    if (resting.empty()) return nearest_at_end;
    std::nth_element(resting.begin(), resting.begin() + resting.size() / 2, resting.end());
    m.resting_distance_m = std::clamp(resting[resting.size() / 2], 0.0, options.observe.max_hidden_offset_m);
    const double threshold = m.approachThreshold(o.contact_distance_m);
    for (size_t i = 0; i < o.track.size() && o.track[i].frame <= o.final_begin; ++i)
        if (m.distances_m[i].second < threshold && o.reliable(o.track[i])) {
            m.approach_end_frame = o.track[i].frame;
            at.distanceAt(o.track[i].centroid_W, &nearest_at_end);
            break;
        }
    return nearest_at_end;
}

// Is that part hidden? Its depth against the nearest surface the camera reads around its pixel.
// With no reading near it at all (a window grown to 17 x 17 pixels, wider than a projector
// shadow), what lies in front is nearer than the sensor's minimum range (the forearm over box 9),
// and at most that far from the camera. Returns how far p_W lies behind that surface at `frame_index`.
double depthBehindSeen(const rgbd::RecordingReader& reader, int frame_index, const Vector3d& p_W,
                       const ObserveOptions& observe) {
    const rgbd::RecordingInfo& info = reader.info();
    const Eigen::Isometry3d X_CW = info.X_WC.inverse();
    const Vector3d p_C = X_CW * p_W;
    const Eigen::Vector2d px = info.intrinsics.project(p_C);
    const rgbd::RgbdFrame frame = reader.readFrame(frame_index);
    const int u0 = static_cast<int>(std::lround(px.x())), v0 = static_cast<int>(std::lround(px.y()));
    const cv::Rect image(0, 0, frame.depth_mm.cols, frame.depth_mm.rows);
    double seen = std::numeric_limits<double>::infinity();
    for (int radius = 2; radius <= 8 && !std::isfinite(seen); radius *= 2)
        for (int v = v0 - radius; v <= v0 + radius; ++v)
            for (int u = u0 - radius; u <= u0 + radius; ++u)
                if (image.contains(cv::Point(u, v)) && frame.depth_mm.at<std::uint16_t>(v, u) > 0)
                    seen = std::min(seen, frame.depth_mm.at<std::uint16_t>(v, u) * info.depth_unit_m);
    if (!std::isfinite(seen) && image.contains(cv::Point(u0, v0))) seen = std::min(p_C.z(), observe.sensor_min_range_m);
    return std::isfinite(seen) ? std::max(0.0, p_C.z() - seen) : 0.0;
}

std::optional<HandModelApproach> fitInScene(const RecordingScene& in, const Observation& o, int human_type,
                                            const HandModelApproachOptions& options) {
    const std::optional<FitFrames> frames = readFitFrames(in, o, options);
    if (!frames) return std::nullopt;
    HandModelApproach m;
    m.human_type = human_type;
    const Fit best = fitTurnAndScale(frames->data, human_type, options.huber_m, m);
    m.fit_rms_m = best.rms;
    m.shift_from_centroid_W = best.t - frames->mean_centroid;
    m.fitted_frames = static_cast<int>(frames->fitted.size());

    const ModelOverTrack at(in.scene, modelCapsules(human_type, m.scale, m.turn_rad, m.left), best.t,
                            frames->mean_centroid);
    const Vector3d nearest_at_end = measureOverTrack(at, o, options, m);
    if (m.approach_end_frame < 0) return m;

    m.nearest_behind_m = depthBehindSeen(in.reader, m.approach_end_frame, nearest_at_end, options.observe);
    m.nearest_W = nearest_at_end;
    m.taken = m.nearest_behind_m > options.hidden_behind_m && m.fit_rms_m <= options.max_fit_rms_m;
    return m;
}

// Whether refineNearRangeTrack has anything to do: warned frames, and a model that fits.
bool refinesNearRange(const Observation& o, const HandModelApproach& m, const HandModelApproachOptions& options) {
    return !o.near_range_frames.empty() && m.fit_rms_m <= options.near_range_max_fit_rms_m;
}

// refineNearRangeTrack, where refinesNearRange.
int refineInScene(const RecordingScene& in, Observation& o, HandModelApproach& m,
                  const HandModelApproachOptions& options) {
    m.depth_frames.clear();
    const rgbd::RecordingReader& reader = in.reader;
    const rgbd::RecordingInfo& info = reader.info();
    ObserveOptions joining = options.observe;
    joining.near_range_join_px = options.near_range_join_px;
    FrameObserver observer(in.scene, joining);
    const Capsules model = modelCapsules(m.human_type, m.scale, m.turn_rad, m.left);
    const Vector3d camera = info.X_WC.translation();
    const Matrix3d R_WC = info.X_WC.linear();
    const rgbd::PinholeIntrinsics& K = info.intrinsics;
    const double k = options.huber_m;
    auto rayOf = [&](int pixel) {
        return Vector3d((R_WC * K.backProject(pixel % K.width, pixel / K.width, 1.0)).normalized());
    };
    // Backwards from the hand at rest, each frame's fit starting from the one after it: the hand
    // moves a few millimetres a frame, its measured centroid there is centimetres off.
    std::optional<Vector3d> next_shift;
    for (auto h = o.track.rbegin(); h != o.track.rend(); ++h) {
        if (!std::binary_search(o.near_range_frames.begin(), o.near_range_frames.end(), h->frame)) {
            next_shift.reset();
            continue;
        }
        const rgbd::RgbdFrame frame = reader.readFrame(h->frame);
        observer.observe(frame, nullptr, h->near_range_depth_m);
        const std::vector<int>& pixels = observer.handPixels();
        const std::vector<Eigen::Vector3f>& points = observer.handPointsW();
        const std::vector<FrameObserver::Depth>& depths = observer.handPixelDepths();
        if (pixels.empty()) {
            next_shift.reset();
            continue;
        }
        // The read points, without the mask's mixed outer pixels, and the pixels put nearer than
        // the range, at most max_points_per_frame of each in the fit.
        cv::Mat inner;
        const int kernel = 2 * options.mask_edge_px + 1;
        cv::erode(observer.handMask(), inner, cv::Mat::ones(kernel, kernel, CV_8U));
        std::vector<Vector3d> reads;
        std::vector<size_t> unread;
        for (size_t j = 0; j < pixels.size(); ++j) {
            if (depths[j] == FrameObserver::Depth::Reading && inner.data[pixels[j]])
                reads.push_back(points[j].cast<double>());
            else if (depths[j] == FrameObserver::Depth::NearRange) unread.push_back(j);
        }
        if (reads.empty() || unread.empty()) {
            next_shift.reset();
            continue;
        }
        std::vector<Vector3d> fit_reads, fit_rays;
        const size_t read_step = std::max<size_t>(1, reads.size() / options.max_points_per_frame);
        const size_t ray_step = std::max<size_t>(1, unread.size() / options.max_points_per_frame);
        for (size_t j = 0; j < reads.size(); j += read_step) fit_reads.push_back(reads[j]);
        for (size_t j = 0; j < unread.size(); j += ray_step) fit_rays.push_back(rayOf(pixels[unread[j]]));

        // The model's translation by Gauss-Newton: read points on its surface, the unread pixels'
        // rays through it (a ray that misses pulls it sideways by the gap).
        Vector3d shift = next_shift.value_or(Vector3d(m.shift_from_centroid_W + h->centroid_W));
        for (int it = 0; it < 20; ++it) {
            Matrix3d A = Matrix3d::Identity() * 1e-6;
            Vector3d b = Vector3d::Zero();
            for (const auto& p : fit_reads) {
                Vector3d n;
                const double r = surfaceDistance(p - shift, model, &n);
                const double w = std::abs(r) <= k ? 1.0 : k / std::abs(r);
                A += w * n * n.transpose();
                b += w * n * r;
            }
            for (const auto& d : fit_rays) {
                Vector3d towards;
                const double gap = rayModelGap(camera - shift, d, model, &towards);
                if (gap <= 0) continue;
                const double w = gap <= k ? 1.0 : k / gap;
                A += w * towards * towards.transpose();
                b -= w * towards * gap;
            }
            const Vector3d step = A.ldlt().solve(b);
            shift += step;
            if (step.norm() < 1e-5) break;
        }
        double sq = 0.0;
        for (const auto& p : fit_reads) sq += std::pow(surfaceDistance(p - shift, model, nullptr), 2);
        const double rms = std::sqrt(sq / fit_reads.size());

        // Each unread pixel's depth where its ray first meets the model's fingers or thumb. The
        // palm's and wrist's are left as they were: the type says little of how the wrist is held
        // (the kettle's, nearer than the range, came out 2-3 cm too near on the model).
        std::vector<std::optional<Vector3d>> on_finger(pixels.size());
        int hits = 0;
        for (size_t j : unread) {
            const std::optional<RayHit> hit = firstHit(camera - shift, rayOf(pixels[j]), model);
            if (!hit) continue;
            ++hits;
            if (hit->part == handpose::HandPart::Finger || hit->part == handpose::HandPart::Thumb)
                on_finger[j] = hit->point + shift;
        }
        const bool fits = rms <= options.near_range_max_fit_rms_m &&
                          hits >= options.near_range_min_cover * static_cast<double>(unread.size());
        next_shift = fits ? std::optional<Vector3d>(shift) : std::nullopt;
        if (!fits || std::none_of(on_finger.begin(), on_finger.end(), [](const auto& p) { return p.has_value(); }))
            continue;
        Vector3d sum = Vector3d::Zero();
        for (size_t j = 0; j < pixels.size(); ++j) sum += on_finger[j] ? *on_finger[j] : points[j].cast<double>();
        h->centroid_W = sum / static_cast<double>(pixels.size());
        m.depth_frames.push_back(h->frame);
    }
    std::reverse(m.depth_frames.begin(), m.depth_frames.end());
    if (!m.depth_frames.empty()) fillApproachLine(o, options.observe);
    return static_cast<int>(m.depth_frames.size());
}

}  // namespace

std::optional<HandModelApproach> fitHandModelApproach(const rgbd::RecordingReader& recording, const Observation& o,
                                                      int human_type, const HandModelApproachOptions& options) {
    grasping::checkHumanType(human_type);
    if (o.final_begin < 0 || o.track.empty()) return std::nullopt;
    return fitInScene(RecordingScene(recording, o.reference_frame, options.observe.scene), o, human_type, options);
}

int refineNearRangeTrack(const rgbd::RecordingReader& recording, Observation& o, HandModelApproach& m,
                         const HandModelApproachOptions& options) {
    m.depth_frames.clear();
    if (!refinesNearRange(o, m, options)) return 0;
    return refineInScene(RecordingScene(recording, o.reference_frame, options.observe.scene), o, m, options);
}

std::string nearRangeDepthNote(const HandModelApproach& m) {
    if (m.depth_frames.empty()) return "";
    const std::string frames = m.depth_frames.size() == 1 ? "1 frame (" + std::to_string(m.depth_frames.front()) + ")"
                                                          : std::to_string(m.depth_frames.size()) + " frames (" +
                                                                std::to_string(m.depth_frames.front()) + "-" +
                                                                std::to_string(m.depth_frames.back()) + ")";
    return "the type " + std::to_string(m.human_type) +
           " hand model gave the fingers nearer than the sensor's range their depth in " + frames;
}

bool applyHandModelApproach(Observation& o, const HandModelApproach& model, const ObserveOptions& options) {
    if (!model.taken || o.approach_end_by_operator || model.approach_end_frame < 0) return false;
    o.approach_end_frame = model.approach_end_frame;
    o.approach_end_by_hand_model = true;
    fillApproachLine(o, options);
    return true;
}

std::optional<HandModelApproach> refineApproachEndByHandModel(const rgbd::RecordingReader& recording, Observation& o,
                                                              int human_type, const HandModelApproachOptions& options) {
    if (human_type < 1 || human_type > 9 || o.status != ObservationStatus::Ok) return std::nullopt;
    if (o.final_begin < 0 || o.track.empty()) return std::nullopt;
    // One scene model for the fit and the near-range depth (0.14 s a recording).
    const RecordingScene in(recording, o.reference_frame, options.observe.scene);
    auto model = fitInScene(in, o, human_type, options);
    if (!model) return model;
    if (refinesNearRange(o, *model, options)) refineInScene(in, o, *model, options);
    applyHandModelApproach(o, *model, options.observe);
    return model;
}

nlohmann::json handModelApproachToJson(const HandModelApproach& m) {
    nlohmann::json distances = nlohmann::json::array();
    for (const auto& [frame, d] : m.distances_m) distances.push_back({frame, d});
    return {{"human_type", m.human_type},
            {"scale", m.scale},
            {"turn_deg", m.turn_rad * 180.0 / M_PI},
            {"hand", m.left ? "left" : "right"},
            {"fit_rms_m", m.fit_rms_m},
            {"fitted_frames", m.fitted_frames},
            {"resting_distance_m", m.resting_distance_m},
            {"approach_end_frame", m.approach_end_frame >= 0 ? nlohmann::json(m.approach_end_frame) : nlohmann::json()},
            {"nearest_behind_m", m.nearest_behind_m},
            {"nearest_W", {m.nearest_W.x(), m.nearest_W.y(), m.nearest_W.z()}},
            {"taken", m.taken},
            {"depth_frames", m.depth_frames},
            {"model_object_distance_m", distances}};
}

}  // namespace grasp::perception
