#include "perception/observer.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>
#include <type_traits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <Eigen/Eigenvalues>
#include <nanoflann.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "grasp/grasp_types.h"
#include "perception/near_range_depth.h"
#include "perception/pixel_grid.h"

namespace grasp::perception {
namespace {

struct PointsAdaptor {
    const std::vector<Eigen::Vector3f>* points;
    size_t kdtree_get_point_count() const { return points->size(); }
    float kdtree_get_pt(size_t i, size_t dim) const { return (*points)[i][static_cast<int>(dim)]; }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
        return false;
    }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>, PointsAdaptor, 3>;

// Distance from p to an axis-aligned box (0 inside).
float boxDistance(const Eigen::Vector3f& p, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
    return (lo - p).cwiseMax(p - hi).cwiseMax(0.0f).norm();
}

// Hand mask values while a frame is examined: a reading, skin waiting for a depth, skin put nearer
// than the sensor's range.
constexpr std::uint8_t kRead = 255, kFill = 128, kNearRange = 192;

// A depth reading in front of the reference: where it had none, or nearer than its limit.
bool inFront(std::uint16_t depth, std::uint16_t limit) { return depth && (!limit || depth < limit); }

// Calls visit(u) for each u in [u0, u1) whose reading lies in front of the reference. Most of the
// work area shows the reference's own surface, so eight pixels at a time are passed over where
// SSE2 is there (all x86-64 has it).
template <class Visit>
void forEachInFront(const std::uint16_t* depth, const std::uint16_t* limit, int u0, int u1, Visit visit) {
    int u = u0;
#if defined(__SSE2__)
    const __m128i zero = _mm_setzero_si128();
    for (; u + 8 <= u1; u += 8) {
        const __m128i d = _mm_loadu_si128(reinterpret_cast<const __m128i*>(depth + u));
        const __m128i l = _mm_loadu_si128(reinterpret_cast<const __m128i*>(limit + u));
        const __m128i no_reading = _mm_cmpeq_epi16(d, zero);
        const __m128i not_nearer = _mm_cmpeq_epi16(_mm_subs_epu16(l, d), zero);         // limit <= depth
        const __m128i behind = _mm_andnot_si128(_mm_cmpeq_epi16(l, zero), not_nearer);  // ... with a limit
        if (_mm_movemask_epi8(_mm_or_si128(no_reading, behind)) == 0xFFFF) continue;
        for (int k = u; k < u + 8; ++k)
            if (inFront(depth[k], limit[k])) visit(k);
    }
#endif
    for (; u < u1; ++u)
        if (inFront(depth[u], limit[u])) visit(u);
}

// Where skin nearer than the sensor's range is put when nothing better is known: 1 cm inside it.
float justInsideRange(const ObserveOptions& options) { return static_cast<float>(options.sensor_min_range_m - 0.01); }

}  // namespace

struct FrameObserver::Impl {
    Impl(const SceneModel& scene, const ObserveOptions& options, cv::Mat& mask);

    const SceneModel& scene;
    const ObserveOptions& options;
    cv::Mat& mask;           ///< FrameObserver's hand mask
    SkinLookup skin;         ///< options.scene.skin, compiled
    SkinLookup shaded_skin;  ///< ... with the relaxed chroma of growShadedSkin
    int width = 0, height = 0;
    // The camera, the work area and the table: fixed for the recording.
    Eigen::Matrix3f R_WC;
    Eigen::Vector3f p_WC, area_lo, area_hi, table_normal;
    float table_offset = 0;           ///< the plane hand_min_height_m above the table: n . p + offset >= 0 above it
    float unit = 0;                   ///< depth unit, metres
    cv::Rect work_area_px;            ///< the work area's box in the image: no pixel outside it back-projects into it
    cv::Rect touched;                 ///< the part of the mask the last frame wrote
    std::vector<float> ray_x, ray_y;  // (u - cx) / fx, (v - cy) / fy
    // The object: its points for the hand's distance, their box, its pixels.
    std::vector<Eigen::Vector3f> distance_points;
    PointsAdaptor adaptor;
    std::unique_ptr<KdTree> tree;
    Eigen::Vector3f object_lo, object_hi;
    cv::Rect object_roi;      // the reference object's pixels' bounding box, with a margin
    cv::Mat object_depth_mm;  // the reference depth at the object's pixels, 0 elsewhere
    // This frame's hand, reused from frame to frame.
    std::vector<int> cand_pixel;  // candidate pixels and their points in W
    std::vector<Eigen::Vector3f> cand_W;
    std::vector<FrameObserver::Depth> cand_depth;  // ... and where each one's depth came from
    std::vector<int> fill_pixel;                   // skin pixels without a usable reading
    std::vector<int> unread_pixel;                 // ... of them, those in blobs without enough readings
    NearestSeed nearest_reading;                   // for their depth: the nearest pixel with a reading
    cv::Rect blob_box;                             // the box of the hand's pixels of both kinds
    BlobLabeller blobs;
    std::vector<int> blob_read, blob_members, grow_front, grow_next;
    std::vector<Eigen::Vector3d> blob_sum;
    std::vector<std::uint8_t> blob_keep;
    cv::Mat near_roi;  // the hand mask, dilated, over the object's ROI
    bool profiling = false;
    FrameObserverProfile profile;

    int labelAt(int pixel) const { return blobs.at(pixel % width - blob_box.x, pixel / width - blob_box.y); }
    bool inWorkArea(const Eigen::Vector3f& p) const {
        return !((p.array() < area_lo.array()).any() || (p.array() > area_hi.array()).any() ||
                 table_normal.dot(p) + table_offset < 0);
    }
    Eigen::Vector3f pointW(int u, int v, float z) const {
        return R_WC * Eigen::Vector3f(ray_x[u] * z, ray_y[v] * z, z) + p_WC;
    }
    /// A reading in front of the reference, inside the work area and above the table: its point in W.
    std::optional<Eigen::Vector3f> handPoint(int u, int v, std::uint16_t d, std::uint16_t limit) const {
        if (!d || (limit && d >= limit)) return std::nullopt;
        const Eigen::Vector3f p = pointW(u, v, unit * d);
        if (!inWorkArea(p)) return std::nullopt;
        return p;
    }
    void addCandidate(int pixel, const Eigen::Vector3f& p_W, std::uint8_t kind) {
        mask.data[pixel] = kind;
        cand_pixel.push_back(pixel);
        cand_W.push_back(p_W);
    }

    bool collectReadSkin(const rgbd::RgbdFrame& frame, cv::Rect& bounds);
    cv::Rect collectUnreadSkin(const rgbd::RgbdFrame& frame, cv::Rect roi);
    void growShadedSkin(const rgbd::RgbdFrame& frame, const cv::Rect& roi);
    int labelBlobs();
    void placeUnreadSkin(const rgbd::RgbdFrame& frame, float near_depth);
    void placeFill(int pixel, float z, bool near_range);
    void joinNearRangeFingers(const cv::Rect& roi, int count, float near_depth);
    void keepHandBlobs(int count);
    void cutForearm();
    void measureHand(const rgbd::RgbdFrame& frame, double near_range_depth_m, HandObservation& h);
    float closestObjectDistanceSq() const;
};

const std::vector<int>& FrameObserver::handPixels() const { return impl_->cand_pixel; }
const std::vector<Eigen::Vector3f>& FrameObserver::handPointsW() const { return impl_->cand_W; }
const std::vector<FrameObserver::Depth>& FrameObserver::handPixelDepths() const { return impl_->cand_depth; }

namespace {

// The work area's box in the image, a margin of 2 pixels around the projections of its corners: a
// point inside the box projects inside them. The whole image where part of the box lies behind the camera.
cv::Rect workAreaInImage(const project::WorkArea& area, const rgbd::RecordingInfo& info) {
    const auto& K = info.intrinsics;
    const cv::Rect image(0, 0, K.width, K.height);
    const Eigen::Isometry3d X_CW = info.X_WC.inverse();
    double u0 = 1e30, v0 = 1e30, u1 = -1e30, v1 = -1e30;
    for (int corner = 0; corner < 8; ++corner) {
        const Eigen::Vector3d p_W(corner & 1 ? area.max_W.x() : area.min_W.x(),
                                  corner & 2 ? area.max_W.y() : area.min_W.y(),
                                  corner & 4 ? area.max_W.z() : area.min_W.z());
        const Eigen::Vector3d p_C = X_CW * p_W;
        if (p_C.z() <= 1e-3) return image;
        const double u = K.fx * p_C.x() / p_C.z() + K.cx, v = K.fy * p_C.y() / p_C.z() + K.cy;
        u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
    }
    const auto lo = [](double x) { return static_cast<int>(std::max(-1e6, std::floor(x))) - 2; };
    const auto hi = [](double x) { return static_cast<int>(std::min(1e6, std::ceil(x))) + 3; };
    return cv::Rect(cv::Point(lo(u0), lo(v0)), cv::Point(hi(u1), hi(v1))) & image;
}

// Shaded skin at the hand's edge keeps the hue of skin with less chroma.
SkinRule shadedSkinRule(const ObserveOptions& options) {
    SkinRule shaded = options.scene.skin;
    shaded.chroma_min = options.shaded_skin_chroma_min;
    return shaded;
}

}  // namespace

FrameObserver::Impl::Impl(const SceneModel& scene_model, const ObserveOptions& observe_options, cv::Mat& hand_mask)
    : scene(scene_model), options(observe_options), mask(hand_mask), skin(observe_options.scene.skin),
      shaded_skin(shadedSkinRule(observe_options)) {
    const auto& info = scene.info;
    const auto& K = info.intrinsics;
    width = K.width, height = K.height;
    R_WC = info.X_WC.linear().cast<float>();
    p_WC = info.X_WC.translation().cast<float>();
    area_lo = options.scene.work_area.min_W.cast<float>();
    area_hi = options.scene.work_area.max_W.cast<float>();
    table_normal = scene.table_W.normal.cast<float>();
    table_offset = static_cast<float>(scene.table_W.offset) - static_cast<float>(options.hand_min_height_m);
    unit = static_cast<float>(info.depth_unit_m);
    work_area_px = workAreaInImage(options.scene.work_area, info);
    ray_x.resize(K.width);
    ray_y.resize(K.height);
    for (int u = 0; u < K.width; ++u) ray_x[u] = static_cast<float>((u - K.cx) / K.fx);
    for (int v = 0; v < K.height; ++v) ray_y[v] = static_cast<float>((v - K.cy) / K.fy);
    // The hand's distance is to the object's seen surface and to what it hides below that.
    distance_points = scene.object_points_W;
    distance_points.insert(distance_points.end(), scene.object_hidden_W.begin(), scene.object_hidden_W.end());
    adaptor.points = &distance_points;
    tree = std::make_unique<KdTree>(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    tree->buildIndex();
    object_lo = scene.object_min_W.cast<float>();
    object_hi = scene.object_max_W.cast<float>();
    for (const auto& p : scene.object_hidden_W) {
        object_lo = object_lo.cwiseMin(p);
        object_hi = object_hi.cwiseMax(p);
    }
    int u0 = K.width, v0 = K.height, u1 = -1, v1 = -1;
    for (int p : scene.object_pixels) {
        const int u = p % K.width, v = p / K.width;
        u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
    }
    const int pad = options.hidden_near_px + 1;
    object_roi = cv::Rect(cv::Point(u0 - pad, v0 - pad), cv::Point(u1 + pad + 1, v1 + pad + 1)) &
                 cv::Rect(0, 0, K.width, K.height);
    mask = cv::Mat::zeros(K.height, K.width, CV_8UC1);
    object_depth_mm = cv::Mat::zeros(K.height, K.width, CV_16UC1);
    for (int p : scene.object_pixels)
        reinterpret_cast<std::uint16_t*>(object_depth_mm.data)[p] = reinterpret_cast<const std::uint16_t*>(
            scene.reference_depth_mm.data)[p];
}

// Candidates with a reading: in front of the reference (or new where it had none), skin, in the work
// area, above the table; one pass over the work area's pixels. `bounds` gets their bounding box.
bool FrameObserver::Impl::collectReadSkin(const rgbd::RgbdFrame& frame, cv::Rect& bounds) {
    const cv::Rect& area = work_area_px;
    int u_min = width, v_min = height, u_max = -1, v_max = -1;
    for (int v = area.y; v < area.y + area.height; ++v) {
        const auto* depth = frame.depth_mm.ptr<std::uint16_t>(v);
        const auto* limit = scene.front_limit_mm.ptr<std::uint16_t>(v);
        const auto* color = frame.color.ptr<cv::Vec3b>(v);
        forEachInFront(depth, limit, area.x, area.x + area.width, [&](int u) {
            if (!skin(color[u][0], color[u][1], color[u][2])) return;
            const auto p = handPoint(u, v, depth[u], limit[u]);
            if (!p) return;
            addCandidate(v * width + u, *p, kRead);
            u_min = std::min(u_min, u), u_max = std::max(u_max, u), v_min = std::min(v_min, v),
            v_max = std::max(v_max, v);
        });
    }
    bounds = cv::Rect(cv::Point(u_min, v_min), cv::Point(u_max + 1, v_max + 1));
    return !cand_pixel.empty();
}

// Skin with no usable reading (none, or not in front of the reference) where the reference was not
// skin, in the box of the candidates grown by a margin (a hand nearer than the minimum range shows
// only its far edge): the Kinect loses thin fingers, grazing skin and anything nearer than its 0.5 m
// minimum range, and a finger resting on the object is within the change threshold of its surface.
// Where that skin runs on out of the box, the box grows on that side (a hand nearer than the range
// shows readings on one edge only); a finger crossing a side leaves many pixels on it, the colour
// rule's scattered misses on the table a few. Returns the box.
cv::Rect FrameObserver::Impl::collectUnreadSkin(const rgbd::RgbdFrame& frame, cv::Rect roi) {
    const int pad = options.fill_margin_px;
    const cv::Rect image(0, 0, width, height);
    roi = cv::Rect(roi.tl() - cv::Point(pad, pad), roi.br() + cv::Point(pad, pad)) & image;
    std::array<cv::Rect, 4> areas{roi, {}, {}, {}};
    for (int grown = 0;; ++grown) {
        for (const cv::Rect& area : areas)
            for (int v = area.y; v < area.y + area.height; ++v) {
                const auto* depth = frame.depth_mm.ptr<std::uint16_t>(v);
                const auto* limit = scene.front_limit_mm.ptr<std::uint16_t>(v);
                const auto* ref_skin = scene.reference_skin.ptr<std::uint8_t>(v);
                const auto* color = frame.color.ptr<cv::Vec3b>(v);
                auto* row = mask.ptr<std::uint8_t>(v);
                for (int u = area.x; u < area.x + area.width; ++u) {
                    const std::uint16_t d = depth[u];
                    if (inFront(d, limit[u]) || ref_skin[u]) continue;
                    if (!skin(color[u][0], color[u][1], color[u][2])) continue;
                    row[u] = kFill;
                    fill_pixel.push_back(v * width + u);
                }
            }
        if (grown == options.fill_grow_steps) break;
        int left = 0, right = 0, top = 0, bottom = 0;
        for (int p : fill_pixel) {
            const int u = p % width, v = p / width;
            left += u < roi.x + 2, right += u >= roi.x + roi.width - 2;
            top += v < roi.y + 2, bottom += v >= roi.y + roi.height - 2;
        }
        const int enough = options.fill_grow_min_pixels;
        const cv::Rect next = cv::Rect(cv::Point(roi.x - (left >= enough ? pad : 0), roi.y - (top >= enough ? pad : 0)),
                                       cv::Point(roi.x + roi.width + (right >= enough ? pad : 0),
                                                 roi.y + roi.height + (bottom >= enough ? pad : 0))) &
                              image;
        if (next == roi) break;
        // The strips the box grew by.
        areas = {cv::Rect(next.x, next.y, next.width, roi.y - next.y),
                 cv::Rect(next.x, roi.y + roi.height, next.width, next.y + next.height - roi.y - roi.height),
                 cv::Rect(next.x, roi.y, roi.x - next.x, roi.height),
                 cv::Rect(roi.x + roi.width, roi.y, next.x + next.width - roi.x - roi.width, roi.height)};
        roi = next;
    }
    return roi;
}

// Shaded skin at the hand's edge: a finger's side turned from the light, on a dark hand most of all,
// keeps the hue of skin but falls under the rule's chroma, and that edge is where the hand comes
// closest to an object beside it. Grown from the hand, a few pixels at most, with a relaxed chroma.
void FrameObserver::Impl::growShadedSkin(const rgbd::RgbdFrame& frame, const cv::Rect& roi) {
    // The front starts as the hand's pixels of both kinds in scan order (all lie in the box).
    grow_next = fill_pixel;
    std::sort(grow_next.begin(), grow_next.end());
    grow_front.resize(cand_pixel.size() + grow_next.size());
    std::merge(cand_pixel.begin(), cand_pixel.end(), grow_next.begin(), grow_next.end(), grow_front.begin());
    for (int step = 0; step < options.shaded_skin_grow_px && !grow_front.empty(); ++step) {
        grow_next.clear();
        for (int p0 : grow_front) {
            const int u0 = p0 % width, v0 = p0 / width;
            for (int dv = -1; dv <= 1; ++dv)
                for (int du = -1; du <= 1; ++du) {
                    const int u = u0 + du, v = v0 + dv;
                    if (!roi.contains(cv::Point(u, v))) continue;
                    const int p = v * width + u;
                    if (mask.data[p]) continue;
                    const cv::Vec3b c = frame.color.at<cv::Vec3b>(v, u);
                    if (!shaded_skin(c[0], c[1], c[2])) continue;
                    const std::uint16_t d = frame.depth_mm.at<std::uint16_t>(v, u);
                    const std::uint16_t limit = scene.front_limit_mm.at<std::uint16_t>(v, u);
                    if (inFront(d, limit)) {
                        const auto q = handPoint(u, v, d, limit);
                        if (!q) continue;
                        addCandidate(p, *q, kRead);
                    } else {
                        if (scene.reference_skin.at<std::uint8_t>(v, u)) continue;
                        mask.data[p] = kFill;
                        fill_pixel.push_back(p);
                    }
                    grow_next.push_back(p);
                }
        }
        std::swap(grow_front, grow_next);
    }
}

// Connected blobs (8-connected) of both kinds, over the box of their pixels; each blob's pixels with
// a reading are counted.
int FrameObserver::Impl::labelBlobs() {
    int u0 = width, v0 = height, u1 = -1, v1 = -1;
    for (const std::vector<int>* pixels : {&cand_pixel, &fill_pixel})
        for (int p : *pixels) {
            const int u = p % width, v = p / width;
            u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
        }
    blob_box = cv::Rect(cv::Point(u0, v0), cv::Point(u1 + 1, v1 + 1));
    const int count = blobs.label(mask(blob_box));
    blob_read.assign(count, 0);
    for (int p : cand_pixel) ++blob_read[labelAt(p)];
    return count;
}

// A skin point at depth z joins the hand unless it would lie behind the reference's surface there
// (the neighbour belongs to another part of the hand) or outside the work area.
void FrameObserver::Impl::placeFill(int p, float z, bool near_range) {
    const int u = p % width, v = p / width;
    const std::uint16_t r = scene.reference_depth_mm.at<std::uint16_t>(v, u);
    const Eigen::Vector3f q = pointW(u, v, z);
    if ((r && z >= unit * r) || !inWorkArea(q)) {
        mask.data[p] = 0;
        return;
    }
    addCandidate(p, q, near_range ? kNearRange : kRead);
}

// Depth for the skin without one: that of the nearest pixel with a reading, in a blob that has enough
// of them. Deep inside skin without readings whose nearest readings are near the sensor's minimum
// range, the skin is nearer than that range (a projector shadow or a mixed edge is a few pixels
// wide): it is put just inside the range, or at `near_depth`, instead of at the far readings beside it.
void FrameObserver::Impl::placeUnreadSkin(const rgbd::RgbdFrame& frame, float near_depth) {
    // The nearest reading of each pixel without one, over the box of the hand's pixels of both kinds:
    // in an L1 distance with no obstacles a way out of that box and back is never the shortest, so
    // the box gives what the whole search area would.
    if (!fill_pixel.empty()) {
        const auto* depth = reinterpret_cast<const std::uint16_t*>(frame.depth_mm.data);
        nearest_reading.compute(blob_box, width, cand_pixel, [&](int p) { return depth[p]; });
    }
    const float near_readings = static_cast<float>(options.sensor_min_range_m + options.near_range_band_m);
    unread_pixel.clear();
    for (int p : fill_pixel) {
        if (blob_read[labelAt(p)] < options.min_read_pixels) {
            mask.data[p] = 0;
            if (options.near_range_join_px > 0) unread_pixel.push_back(p);
            continue;
        }
        const int u = p % width, v = p / width;
        float z = unit * nearest_reading.value(u, v);
        bool near_range = false;
        if (z < near_readings && nearest_reading.distance(u, v) > options.deep_unread_px) {
            near_range = true;
            z = std::min(z, near_depth);
        }
        placeFill(p, z, near_range);
    }
}

// Skin without a single reading beside skin nearer than the range is nearer than the range too:
// fingers raised towards the camera, each its own blob in the mask. Joined finger by finger, each
// within near_range_join_px of one joined before.
void FrameObserver::Impl::joinNearRangeFingers(const cv::Rect& roi, int count, float near_depth) {
    const int k = 2 * options.near_range_join_px + 1;
    const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
    std::vector<std::uint8_t> joined(count, 0);
    for (bool grew = true; grew;) {
        grew = false;
        cv::Mat near = mask(roi) == kNearRange, reach;
        if (cv::countNonZero(near) == 0) break;
        cv::dilate(near, reach, kernel);
        std::vector<std::uint8_t> touches(count, 0);
        for (int p : unread_pixel) {
            const int u = p % width - roi.x, v = p / width - roi.y;
            if (reach.at<std::uint8_t>(v, u)) touches[labelAt(p)] = 1;
        }
        for (int p : unread_pixel) {
            const int l = labelAt(p);
            if (!touches[l] || joined[l]) continue;
            placeFill(p, near_depth, true);
            grew = true;
        }
        for (int l = 0; l < count; ++l) joined[l] |= touches[l];
    }
}

// The largest blob and those whose centroid lies near it are the hand; the rest leaves the mask.
void FrameObserver::Impl::keepHandBlobs(int count) {
    blob_sum.assign(count, Eigen::Vector3d::Zero());
    blob_members.assign(count, 0);
    for (size_t i = 0; i < cand_pixel.size(); ++i) {
        const int l = labelAt(cand_pixel[i]);
        blob_sum[l] += cand_W[i].cast<double>();
        ++blob_members[l];
    }
    int largest = 0;
    for (int l = 1; l < count; ++l)
        if (blob_members[l] > blob_members[largest] || largest == 0) largest = l;
    blob_keep.assign(count, 0);
    if (largest > 0 && blob_members[largest] >= options.min_blob_pixels) {
        const Eigen::Vector3d c = blob_sum[largest] / blob_members[largest];
        for (int l = 1; l < count; ++l)
            blob_keep[l] = blob_members[l] >= options.min_blob_pixels &&
                           (blob_sum[l] / blob_members[l] - c).norm() <= options.blob_join_m;
    }
    size_t w = 0;
    for (size_t i = 0; i < cand_pixel.size(); ++i) {
        if (blob_keep[labelAt(cand_pixel[i])]) {
            cand_pixel[w] = cand_pixel[i];
            cand_W[w++] = cand_W[i];
        } else {
            mask.data[cand_pixel[i]] = 0;
        }
    }
    cand_pixel.resize(w);
    cand_W.resize(w);
}

// Hand/forearm separation: a skin region longer than a hand is cut at hand length from its end
// nearest the object.
void FrameObserver::Impl::cutForearm() {
    const size_t w = cand_W.size();
    if (w < 2) return;
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    for (const auto& p : cand_W) mean += p;
    mean /= static_cast<float>(w);
    Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
    for (const auto& p : cand_W) cov += (p - mean) * (p - mean).transpose();
    const Eigen::Vector3f axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f>(cov).eigenvectors().col(2);
    float s_min = 1e9f, s_max = -1e9f;
    for (const auto& p : cand_W)
        s_min = std::min(s_min, axis.dot(p - mean)), s_max = std::max(s_max, axis.dot(p - mean));
    const float L = static_cast<float>(options.max_hand_length_m);
    if (s_max - s_min <= L) return;
    const Eigen::Vector3f oc = 0.5f * (object_lo + object_hi);
    const bool from_max = axis.dot(oc - mean) > 0;  // the end nearer the object
    size_t k = 0;
    for (size_t i = 0; i < w; ++i) {
        const float s = axis.dot(cand_W[i] - mean);
        if (from_max ? s >= s_max - L : s <= s_min + L) {
            cand_pixel[k] = cand_pixel[i];
            cand_W[k++] = cand_W[i];
        } else {
            mask.data[cand_pixel[i]] = 0;
        }
    }
    cand_pixel.resize(k);
    cand_W.resize(k);
}

// Closest squared distance to the object over at most max_distance_queries hand points, evenly
// strided. The camera sees the hand's near side. Where the hand lies in front of the object, its far
// side, about a finger's thickness further along the ray, is what comes closest (from above, the back
// of the hand is all there is to see), so there the gap along the ray less that thickness bounds the
// distance too. The kd-tree is asked only where a point could still come nearer than the best so far
// (its distance to the object's box, or to the last point asked, less that point's distance, says it
// cannot otherwise), the point nearest the box first, and not at all once the best is 0: the minimum
// is the same as asking at every point.
float FrameObserver::Impl::closestObjectDistanceSq() const {
    const Eigen::RowVector3f depth_axis = R_WC.col(2).transpose();  // camera z of a point in W
    const size_t stride = std::max<size_t>(1, cand_W.size() / std::max(1, options.max_distance_queries));
    const float thickness = static_cast<float>(options.hand_thickness_m);
    float best_sq = std::numeric_limits<float>::infinity();
    auto nearestSq = [&](size_t i) {
        unsigned int index = 0;
        float dist_sq = 0;
        tree->knnSearch(cand_W[i].data(), 1, &index, &dist_sq);
        return dist_sq;
    };
    // Seed the best with the point nearest the object's box.
    size_t seed = 0;
    float seed_box = std::numeric_limits<float>::infinity();
    for (size_t i = 0; i < cand_W.size(); i += stride) {
        const float bd = boxDistance(cand_W[i], object_lo, object_hi);
        if (bd < seed_box) seed_box = bd, seed = i;
    }
    if (!cand_W.empty()) best_sq = nearestSq(seed);
    Eigen::Vector3f last_p = cand_W.empty() ? Eigen::Vector3f::Zero() : cand_W[seed];
    float last_d = std::sqrt(best_sq);
    for (size_t i = 0; i < cand_W.size() && best_sq > 0.0f; i += stride) {
        const int pixel = cand_pixel[i];
        if (const std::uint16_t z_object = reinterpret_cast<const std::uint16_t*>(object_depth_mm.data)[pixel]) {
            const float ray = std::sqrt(1.0f + ray_x[pixel % width] * ray_x[pixel % width] +
                                        ray_y[pixel / width] * ray_y[pixel / width]);
            const float gap = (unit * z_object - depth_axis * (cand_W[i] - p_WC)) * ray - thickness;
            best_sq = std::min(best_sq, std::max(0.0f, gap) * std::max(0.0f, gap));
        }
        const float bd = boxDistance(cand_W[i], object_lo, object_hi);
        if (bd * bd >= best_sq || i == seed) continue;
        const float bound = last_d - (cand_W[i] - last_p).norm();  // triangle inequality
        if (bound > 0.0f && bound * bound >= best_sq * 1.0001f) continue;
        const float dist_sq = nearestSq(i);
        best_sq = std::min(best_sq, dist_sq);
        last_p = cand_W[i];
        last_d = std::sqrt(dist_sq);
    }
    return best_sq;
}

// The seen hand's figures: where each pixel's depth came from, its shares of readings and of skin
// nearer than the range, whether it touches the image's border, its centroid and area.
void FrameObserver::Impl::measureHand(const rgbd::RgbdFrame& frame, double near_range_depth_m, HandObservation& h) {
    h.seen = true;
    int read = 0, near_range = 0;
    for (size_t i = 0; i < cand_pixel.size(); ++i) {
        const int p = cand_pixel[i];
        const std::uint16_t d = reinterpret_cast<const std::uint16_t*>(frame.depth_mm.data)[p];
        const std::uint16_t limit = reinterpret_cast<const std::uint16_t*>(scene.front_limit_mm.data)[p];
        if (inFront(d, limit)) {
            ++read;
            cand_depth[i] = Depth::Reading;
        }
        if (mask.data[p] == kNearRange) {
            ++near_range;
            cand_depth[i] = Depth::NearRange;
            mask.data[p] = kRead;
        }
    }
    h.read_fraction = static_cast<double>(read) / h.pixels;
    h.near_range_fraction = static_cast<double>(near_range) / h.pixels;
    if (near_range > 0 && near_range_depth_m > 0)
        h.near_range_depth_m = std::min<double>(justInsideRange(options), near_range_depth_m);
    // Within a few pixels of the image's border: the rows and columns there back-project out of the
    // work area or have no reading, so a hand reaching them is cut by the edge of the view.
    const int edge = options.view_edge_px;
    for (int p : cand_pixel) {
        const int u = p % width, v = p / width;
        if (u < edge || v < edge || u >= width - edge || v >= height - edge) {
            h.at_view_edge = true;
            break;
        }
    }
    const Eigen::RowVector3f depth_axis = R_WC.col(2).transpose();
    const auto& K = scene.info.intrinsics;
    const double pixel_area = 1.0 / (K.fx * K.fy);  // a pixel's footprint at depth z is z^2 times this
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : cand_W) {
        c += p.cast<double>();
        const double z = depth_axis * (p - p_WC);
        h.area_m2 += z * z * pixel_area;
    }
    h.centroid_W = c / h.pixels;
}

FrameObserver::FrameObserver(const SceneModel& scene, const ObserveOptions& options)
    : scene_(scene), options_(options), impl_(std::make_unique<Impl>(scene_, options_, mask_)) {}

FrameObserver::~FrameObserver() = default;

const char* FrameObserverProfile::stepName(int step) {
    static const char* const names[kSteps] = {"read_skin",  "unread_skin", "shaded_skin",  "blobs",    "unread_depth",
                                              "hand_blobs", "forearm",     "hand_figures", "distance", "hidden"};
    return step >= 0 && step < kSteps ? names[step] : "?";
}

void FrameObserver::enableProfile(bool on) {
    impl_->profiling = on;
    impl_->profile = {};
}

const FrameObserverProfile& FrameObserver::profile() const { return impl_->profile; }

HandObservation FrameObserver::observe(const rgbd::RgbdFrame& frame, std::vector<std::uint8_t>* hidden,
                                       double near_range_depth_m) {
    Impl& m = *impl_;
    const auto& K = scene_.info.intrinsics;
    if (frame.depth_mm.type() != CV_16UC1 || frame.depth_mm.cols != K.width || frame.depth_mm.rows != K.height)
        throw InputError("frame " + std::to_string(frame.index) + ": depth must be 16-bit, " + std::to_string(K.width) +
                         "x" + std::to_string(K.height));
    if (frame.color.type() != CV_8UC3 || frame.color.size() != frame.depth_mm.size())
        throw InputError("frame " + std::to_string(frame.index) + ": colour must be 8-bit BGR of the depth's size");
    // Each step, timed where profiling is on.
    auto step = [&](FrameObserverProfile::Step which, auto&& run) {
        if (!m.profiling) return run();
        const auto t0 = std::chrono::steady_clock::now();
        const auto done = [&] {
            m.profile.seconds[which] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        };
        if constexpr (std::is_void_v<decltype(run())>) {
            run();
            done();
        } else {
            auto result = run();
            done();
            return result;
        }
    };

    HandObservation h;
    h.frame = frame.index;
    m.cand_pixel.clear();
    m.cand_W.clear();
    m.fill_pixel.clear();
    if (!m.touched.empty()) mask_(m.touched).setTo(0);  // only the last frame wrote there
    m.touched = m.work_area_px;
    cv::Rect roi;
    if (step(FrameObserverProfile::ReadSkin, [&] { return m.collectReadSkin(frame, roi); })) {
        // Skin without a reading counts only as part of a blob with readings, and takes the depth of
        // the nearest hand pixel with one.
        roi = step(FrameObserverProfile::UnreadSkin, [&] { return m.collectUnreadSkin(frame, roi); });
        m.touched |= roi;
        if (options_.shaded_skin_grow_px > 0)
            step(FrameObserverProfile::ShadedSkin, [&] { m.growShadedSkin(frame, roi); });
        const int count = step(FrameObserverProfile::Blobs, [&] { return m.labelBlobs(); });
        const float too_near = justInsideRange(options_);
        const float near_depth = near_range_depth_m > 0 ? std::min(too_near, static_cast<float>(near_range_depth_m))
                                                        : too_near;
        step(FrameObserverProfile::UnreadDepth, [&] {
            m.placeUnreadSkin(frame, near_depth);
            if (options_.near_range_join_px > 0 && !m.unread_pixel.empty())
                m.joinNearRangeFingers(roi, count, near_depth);
        });
        step(FrameObserverProfile::HandBlobs, [&] { m.keepHandBlobs(count); });
        step(FrameObserverProfile::Forearm, [&] { m.cutForearm(); });
    }
    h.pixels = static_cast<int>(m.cand_W.size());
    m.cand_depth.assign(m.cand_pixel.size(), Depth::Neighbour);
    if (h.pixels >= options_.min_hand_pixels) {
        step(FrameObserverProfile::HandFigures, [&] { m.measureHand(frame, near_range_depth_m, h); });
        const float distance_sq = step(FrameObserverProfile::Distance, [&] { return m.closestObjectDistanceSq(); });
        h.object_distance_m = std::sqrt(static_cast<double>(distance_sq));
    } else {
        mask_(m.touched).setTo(0);
        m.cand_W.clear();
        m.cand_pixel.clear();
    }
    if (hidden) step(FrameObserverProfile::Hidden, [&] { markHidden(frame, *hidden); });
    ++m.profile.frames;
    return h;
}

namespace {

// Bluer than red: skin of every tone is redder than it is blue, a shaded edge of it too.
bool sleeveColoured(const cv::Vec3b& bgr) { return bgr[0] > bgr[2]; }

// The sum of the channels' differences.
int colourDifference(const cv::Vec3b& a, const cv::Vec3b& b) {
    return std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]);
}

}  // namespace

void FrameObserver::markHidden(const rgbd::RgbdFrame& frame, std::vector<std::uint8_t>& hidden) {
    Impl& m = *impl_;
    const auto& K = scene_.info.intrinsics;
    // Hidden reference object points: the hand in front of them, or, right next to the hand,
    // something else in front that is not sleeve-coloured (skin the colour rule missed) or a
    // missing reading (the hand's mixed edge pixels), either only where the colour has changed.
    // Only the hand counts: where the sleeve hides the object, nothing touches it (a wrist turned
    // under the sleeve can put the sleeve's edge over the object's far edge).
    const cv::Rect& r = m.object_roi;
    const int k = 2 * options_.hidden_near_px + 1;
    cv::dilate(mask_(r), m.near_roi, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
    // Without colour, depth alone decides. A pixel whose colour is still the reference's (within
    // colour_change) still shows the object, whatever its depth says (a reading lost in the
    // projector's shadow beside a finger).
    const bool colour = frame.color.type() == CV_8UC3 && frame.color.size() == mask_.size();
    const bool reference_colour = colour && scene_.reference_color.size() == frame.color.size();
    auto hides = [&](int p) -> std::uint8_t {
        const int u = p % K.width, v = p / K.width;
        if (mask_.at<std::uint8_t>(v, u)) return 1;
        if (!r.contains(cv::Point(u, v)) || !m.near_roi.at<std::uint8_t>(v - r.y, u - r.x)) return 0;
        const std::uint16_t depth = frame.depth_mm.at<std::uint16_t>(v, u),
                            limit = scene_.front_limit_mm.at<std::uint16_t>(v, u);
        const bool in_front = limit && depth && depth < limit &&
                              !(colour && sleeveColoured(frame.color.at<cv::Vec3b>(v, u)));
        if (depth != 0 && !in_front) return 0;
        return !reference_colour ||
               colourDifference(frame.color.at<cv::Vec3b>(v, u), scene_.reference_color.at<cv::Vec3b>(v, u)) >
                   options_.colour_change;
    };
    hidden.resize(scene_.object_pixels.size() + scene_.object_low_pixels.size());
    size_t i = 0;
    for (int p : scene_.object_pixels) hidden[i++] = hides(p);
    for (int p : scene_.object_low_pixels) hidden[i++] = hides(p);
}

namespace {

std::string nearRangeWarning(const Observation& o, const ObserveOptions& options) {
    if (o.near_range_frames.empty() || static_cast<int>(o.near_range_frames.size()) < options.near_range_warn_frames)
        return "";
    std::ostringstream msg;
    msg << "the hand came nearer than the sensor's " << options.sensor_min_range_m << " m minimum range in "
        << o.near_range_frames.size() << " frames (" << o.near_range_frames.front() << "-" << o.near_range_frames.back()
        << "): the depth of its unread part there is a guess";
    const auto placed = std::count_if(o.track.begin(), o.track.end(),
                                      [](const HandObservation& h) { return h.near_range_depth_m > 0; });
    if (placed > 0)
        msg << " (placed in " << placed << " of them by the hand's depth profile in frame "
            << o.near_range_profile_frame << "), so its track and distance there may be a centimetre or more off";
    else msg << ", so its track and distance there may be centimetres off";
    msg << "; show the grasp further from the camera";
    return msg.str();
}

}  // namespace

std::string statusName(ObservationStatus s) {
    switch (s) {
        case ObservationStatus::Ok: return "ok";
        case ObservationStatus::NoHandSeen: return "no hand seen";
        case ObservationStatus::NeverReached: return "hand never reached the object";
        case ObservationStatus::NeverStill: return "hand never came to rest at the object";
    }
    return "?";
}

namespace {

// The resting hand's median of a per-frame figure, over the final grasp stage (0 without one).
double restingMedian(const Observation& o, double HandObservation::*figure) {
    std::vector<double> values;
    for (const auto& h : o.track)
        if (o.final_begin >= 0 && h.frame >= o.final_begin && h.frame <= o.final_end) values.push_back(h.*figure);
    if (values.empty()) return 0.0;
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    return values[values.size() / 2];
}

}  // namespace

void fillApproachLine(Observation& o, const ObserveOptions& options) {
    // A hand at the edge of the view that shows much less of itself than at rest is partly out of
    // it: entering the image, its visible centroid moves with what comes into sight, not with the
    // wrist. (The area alone would not tell: a hand in full view may show half its resting area as
    // it turns.)
    const double resting_area = restingMedian(o, &HandObservation::area_m2);
    auto inFullView = [&](const HandObservation& h) {
        return !h.at_view_edge || h.area_m2 >= options.full_view_area_share * resting_area;
    };
    auto lineFrame = [&](const HandObservation& h) { return o.reliable(h) && inFullView(h); };
    o.approach_line_frames.clear();
    o.approach_group.clear();
    for (const auto& h : o.track)
        if (lineFrame(h) && (o.approach_end_frame < 0 || h.frame <= o.approach_end_frame))
            o.approach_line_frames.push_back(h.frame);
    o.approach_track_unreliable = static_cast<int>(o.approach_line_frames.size()) < options.min_line_frames;
    if (o.approach_track_unreliable && o.final_begin >= 0)
        for (const auto& h : o.track)
            if (lineFrame(h) && h.frame > o.approach_end_frame && h.frame <= o.final_begin)
                o.approach_line_frames.push_back(h.frame);

    // The approach group from the track's chord over the second half of the approach line's frames:
    // early on the hand is entering the view (or nearer than the sensor's minimum range), and its
    // visible centroid moves with what comes into sight more than with the hand.
    std::vector<Eigen::Vector3d> approach;
    size_t next = 0;
    for (const auto& h : o.track)
        if (next < o.approach_line_frames.size() && h.frame == o.approach_line_frames[next]) {
            approach.push_back(h.centroid_W);
            ++next;
        }
    if (approach.size() >= 2) {
        const Eigen::Vector3d chord = approach.back() - approach[approach.size() / 2];
        if (chord.norm() > 0.02) {
            int axis = 0;
            chord.cwiseAbs().maxCoeff(&axis);
            o.approach_group = grasping::groupName(static_cast<grasping::ApproachGroup>(axis));
        }
    }
}

namespace {

// The camera depths of the last observed frame's hand pixels, or of those with a reading of their own.
std::vector<float> handCameraDepths(const FrameObserver& observer, const Eigen::Isometry3f& X_CW, bool read_only) {
    std::vector<float> z;
    const auto& points = observer.handPointsW();
    const auto& kinds = observer.handPixelDepths();
    for (size_t i = 0; i < points.size(); ++i)
        if (!read_only || kinds[i] == FrameObserver::Depth::Reading) z.push_back((X_CW * points[i]).z());
    return z;
}

// What the depth profile needs of a frame the operator is warned of, kept as it is first observed.
struct NearRangeFrame {
    int frame = 0;
    int pixels = 0, near_range = 0;
    std::vector<float> read_m;  ///< its hand pixels' own readings, camera z
};

NearRangeFrame nearRangeFrame(const FrameObserver& observer, const HandObservation& h, const Eigen::Isometry3f& X_CW) {
    const auto& kinds = observer.handPixelDepths();
    return {h.frame, h.pixels,
            static_cast<int>(std::count(kinds.begin(), kinds.end(), FrameObserver::Depth::NearRange)),
            handCameraDepths(observer, X_CW, true)};
}

// Depths for the skin put nearer than the range in the frames the operator is warned of, from the
// depth profile of the hand in its best-read frame among the others (near_range_depth.h). Sets
// o.near_range_profile_frame where any frame takes one.
std::map<int, double> nearRangeDepths(const rgbd::RecordingReader& reader, FrameObserver& observer, Observation& o,
                                      const std::vector<NearRangeFrame>& warned, const Eigen::Isometry3f& X_CW,
                                      const ObserveOptions& options) {
    std::map<int, double> depths;
    // As for the warning: in fewer frames, a dropout can look the same, and the profile's depth is
    // then no better a guess than the observer's.
    if (static_cast<int>(warned.size()) < std::max(1, options.near_range_warn_frames)) return depths;
    int profile_frame = -1;
    double best_read = options.near_range_profile_min_read;
    for (const auto& h : o.track) {
        if (h.near_range_fraction < options.near_range_warn_share && h.read_fraction >= best_read) {
            best_read = h.read_fraction;
            profile_frame = h.frame;
        }
    }
    if (profile_frame < 0 || !observer.observe(reader.readFrame(profile_frame)).seen) return depths;
    const DepthProfile profile(handCameraDepths(observer, X_CW, false));
    for (const NearRangeFrame& f : warned)
        if (const auto z = nearRangeDepth(profile, f.read_m, f.pixels, f.near_range, justInsideRange(options)))
            depths[f.frame] = *z;
    if (!depths.empty()) o.near_range_profile_frame = profile_frame;
    return depths;
}

}  // namespace

namespace {

// The near-range depth each frame's unread skin took from the hand's depth profile; 0 for none.
struct NearRangeDepths {
    std::map<int, double> by_frame;
    double at(int frame) const {
        const auto it = by_frame.find(frame);
        return it == by_frame.end() ? 0.0 : it->second;
    }
};

// Every frame's hand, in one pass; then the frames whose hand came nearer than the range again, with
// their unread skin placed by the hand's depth profile, so that the stages and the approach end judge
// its distance by that depth too. Returns nothing when the progress callback cancelled the pass.
std::optional<NearRangeDepths> trackHand(const rgbd::RecordingReader& reader, FrameObserver& observer, Observation& o,
                                         const ObserveOptions& options, const rgbd::ProgressFn& progress) {
    const int frames = reader.frameCount();
    const Eigen::Isometry3f X_CW = reader.info().X_WC.inverse().cast<float>();
    std::vector<NearRangeFrame> warned;
    for (int i = 0; i < frames; ++i) {
        const HandObservation h = observer.observe(reader.readFrame(i));
        if (h.seen) o.track.push_back(h);
        if (h.seen && h.near_range_fraction >= options.near_range_warn_share)
            warned.push_back(nearRangeFrame(observer, h, X_CW));
        if (progress && !progress(i + 1, frames)) return std::nullopt;
    }
    NearRangeDepths near{nearRangeDepths(reader, observer, o, warned, X_CW, options)};
    for (auto& h : o.track)
        if (const double z = near.at(h.frame); z > 0)
            if (const HandObservation again = observer.observe(reader.readFrame(h.frame), nullptr, z); again.seen)
                h = again;
    return near;
}

// The final grasp stage: the longest run of still frames with the hand at the object (o.final_begin,
// o.final_end). Runs are found before the approach end is known (that needs the stage). Returns the
// hand's median distance to the object over the stage.
double findFinalStage(Observation& o, double fps, const ObserveOptions& options) {
    const double at_object_m = options.contact_distance_m + options.max_hidden_offset_m;
    const size_t baseline = static_cast<size_t>(std::max(1, options.still_baseline_frames));
    std::vector<double> run_distances;
    int run_begin = -1, run_length = 0, best_length = 0;
    double final_distance = 0.0;
    auto closeRun = [&](int last_frame) {
        if (run_length >= options.still_frames && run_length > best_length) {
            std::nth_element(run_distances.begin(), run_distances.begin() + run_distances.size() / 2,
                             run_distances.end());
            const double median = run_distances[run_distances.size() / 2];
            if (median < at_object_m) {
                best_length = run_length;
                final_distance = median;
                o.final_begin = run_begin;
                o.final_end = last_frame;
            }
        }
        run_length = 0;
        run_begin = -1;
        run_distances.clear();
    };
    for (size_t k = 0; k < o.track.size(); ++k) {
        const HandObservation& h = o.track[k];
        const bool follows = k > 0 && o.track[k - 1].frame == h.frame - 1;
        if (!follows && run_length > 0) closeRun(o.track[k - 1].frame);
        // Speed over a few frames: one frame's step is mostly the centroid's jitter where part of
        // the hand has no reading.
        bool still = false;
        if (follows && k >= baseline) {
            const HandObservation& back = o.track[k - baseline];
            if (back.frame == h.frame - static_cast<int>(baseline))
                still = (h.centroid_W - back.centroid_W).norm() * fps / static_cast<double>(baseline) <
                        options.still_speed_mps;
        }
        if (still) {
            if (run_length == 0) run_begin = h.frame - 1;
            ++run_length;
            run_distances.push_back(h.object_distance_m);
        } else if (run_length > 0) {
            closeRun(h.frame - 1);
        }
    }
    if (run_length > 0) closeRun(o.track.back().frame);
    return final_distance;
}

// The approach end. A grasping hand touches the object, so whatever distance the camera still
// measures in the final stage is the part of the hand it cannot see (from above: the fingers under
// the back of the hand); the threshold grows by that much. The operator's choice is checked and taken
// instead where there is one.
void findApproachEnd(Observation& o, double final_distance_m, const ObserveOptions& options) {
    o.hidden_offset_m = o.final_begin >= 0 ? std::min(final_distance_m, options.max_hidden_offset_m) : 0.0;
    o.contact_distance_m = options.contact_distance_m;
    const double threshold = o.approachThreshold();
    // Frames whose hand has its own readings about as much as the resting hand's are reliable.
    o.min_reliable_read_fraction = options.reliable_read_share * restingMedian(o, &HandObservation::read_fraction);
    if (options.approach_end_frame) {
        const int end = *options.approach_end_frame;
        const std::string chosen = o.recording + ": the approach end chosen, frame " + std::to_string(end);
        if (std::none_of(o.track.begin(), o.track.end(), [&](const HandObservation& h) { return h.frame == end; }))
            throw InputError(chosen + ", shows no hand");
        if (o.final_begin >= 0 && end > o.final_begin)
            throw InputError(chosen + ", is after the final grasp stage begins (frame " +
                             std::to_string(o.final_begin) + ")");
        o.approach_end_frame = end;
        o.approach_end_by_operator = true;
        return;
    }
    for (const auto& h : o.track) {
        if (o.final_begin >= 0 && h.frame > o.final_begin) break;
        if (h.object_distance_m < threshold && o.reliable(h)) {
            o.approach_end_frame = h.frame;
            break;
        }
    }
    if (o.final_begin >= 0 && o.approach_end_frame < 0) o.approach_end_frame = o.final_begin;
}

// The "no result" outcomes, in the order they are decided; true when the observation has none.
bool setNoResultStatus(Observation& o, const ObserveOptions& options) {
    if (o.approach_end_frame < 0) {
        double closest = std::numeric_limits<double>::infinity();
        for (const auto& h : o.track) closest = std::min(closest, h.object_distance_m);
        o.status = ObservationStatus::NeverReached;
        o.message = o.recording + ": hand never reached the object (closest " +
                    std::to_string(static_cast<int>(std::lround(closest * 1000))) + " mm, threshold " +
                    std::to_string(static_cast<int>(std::lround(options.contact_distance_m * 1000))) + " mm)";
        return true;
    }
    if (o.final_begin < 0) {
        o.status = ObservationStatus::NeverStill;
        o.message = o.recording + ": hand never came to rest at the object after frame " +
                    std::to_string(o.approach_end_frame);
        return true;
    }
    return false;
}

// Which object points (scene.object_points_W, then object_low_points_W) lie nearest the hands
// given (each frame's hand points): those whose mean distance to the hand is within `band_m` of the
// smallest, and within `patch_m` of the point that has it (a fingertip's reach: a hand resting beside
// a rim lies near much of it, but touches it where it comes nearest). The mean over the frames keeps
// the choice steady where thumb and finger come about as near.
std::vector<std::uint8_t> nearestToHand(const SceneModel& scene, const std::vector<std::vector<Eigen::Vector3f>>& hands,
                                        double band_m, double patch_m) {
    std::vector<const Eigen::Vector3f*> points;
    for (const auto& p : scene.object_points_W) points.push_back(&p);
    for (const auto& p : scene.object_low_points_W) points.push_back(&p);
    std::vector<double> mean(points.size(), 0.0);
    int frames = 0;
    for (const auto& hand : hands) {
        if (hand.empty()) continue;
        ++frames;
        PointsAdaptor adaptor{&hand};
        KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
        tree.buildIndex();
        for (size_t i = 0; i < points.size(); ++i) {
            unsigned int index = 0;
            float squared = 0.0f;
            tree.knnSearch(points[i]->data(), 1, &index, &squared);
            mean[i] += std::sqrt(squared);
        }
    }
    std::vector<std::uint8_t> chosen(points.size(), 0);
    if (frames == 0 || points.empty()) return chosen;
    const size_t touch = std::min_element(mean.begin(), mean.end()) - mean.begin();
    for (size_t i = 0; i < points.size(); ++i)
        chosen[i] = mean[i] <= mean[touch] + frames * band_m && (*points[i] - *points[touch]).norm() <= patch_m;
    return chosen;
}

// The contact candidates: the reference object points, and those of its low surface, hidden in the
// final stage's last contact_window still frames (its first frame is the one before the hand came to
// rest). Where the hand hides none of them (a rim pinched from the side, the fingers beside it as
// the camera sees them), those nearest the hand in those frames instead.
void findContactCandidates(const rgbd::RecordingReader& reader, FrameObserver& observer, const SceneModel& scene,
                           const NearRangeDepths& near, Observation& o, const ObserveOptions& options) {
    std::vector<int> hidden_count(scene.object_pixels.size() + scene.object_low_pixels.size(), 0);
    std::vector<std::uint8_t> hidden;
    std::vector<std::vector<Eigen::Vector3f>> hands;  // each window frame's hand points, W
    const int window_begin = std::max(o.final_begin + 1, o.final_end - options.contact_window + 1);
    for (int f = window_begin; f <= o.final_end; ++f) {
        observer.observe(reader.readFrame(f), &hidden, near.at(f));
        for (size_t i = 0; i < hidden.size(); ++i) hidden_count[i] += hidden[i];
        hands.push_back(observer.handPointsW());
    }
    const int window = o.final_end - window_begin + 1;
    const int need = std::max(1, static_cast<int>(std::ceil(options.contact_stable_fraction * window)));
    const auto stable = [&](const std::vector<int>& counts) {
        return std::count_if(counts.begin(), counts.end(), [&](int c) { return c >= need; });
    };
    o.contacts_nearest_hand = stable(hidden_count) == 0 && options.nearest_contact_band_m > 0.0;
    std::vector<int> counts = hidden_count;
    if (o.contacts_nearest_hand) {
        const std::vector<std::uint8_t> nearest = nearestToHand(scene, hands, options.nearest_contact_band_m,
                                                                options.nearest_contact_patch_m);
        for (size_t i = 0; i < counts.size(); ++i) counts[i] = nearest[i] ? need : 0;
    }
    o.contact_min_W = Eigen::Vector3d::Constant(1e30);
    o.contact_max_W = Eigen::Vector3d::Constant(-1e30);
    const size_t standing = scene.object_points_W.size();
    for (size_t i = 0; i < counts.size(); ++i) {
        if (counts[i] < need) continue;
        ++o.contact_count;
        const Eigen::Vector3d p =
            (i < standing ? scene.object_points_W[i] : scene.object_low_points_W[i - standing]).cast<double>();
        o.contact_min_W = o.contact_min_W.cwiseMin(p);
        o.contact_max_W = o.contact_max_W.cwiseMax(p);
    }
    if (o.contact_count == 0) o.contact_min_W = o.contact_max_W = Eigen::Vector3d::Zero();
}

}  // namespace

Observation observeRecording(const std::filesystem::path& recording, const ObserveOptions& options,
                             const rgbd::ProgressFn& progress) {
    return observeRecording(rgbd::RecordingReader(recording), options, progress);
}

Observation observeRecording(const rgbd::RecordingReader& reader, const ObserveOptions& options,
                             const rgbd::ProgressFn& progress) {
    checkRecordingGeometry(reader.info(), reader.path().string());
    const int reference = options.reference_frame ? *options.reference_frame
                                                  : chooseReferenceFrame(reader, options.scene);
    const SceneModel scene = buildSceneModel(reader, reference, options.scene);
    FrameObserver observer(scene, options);

    Observation o;
    o.recording = reader.path().string();
    o.frame_count = reader.frameCount();
    o.reference_frame = reference;
    o.table_W = scene.table_W;
    o.object_min_W = scene.object_min_W;
    o.object_max_W = scene.object_max_W;
    o.object_points = static_cast<int>(scene.object_points_W.size());

    const NearRangeDepths near = trackHand(reader, observer, o, options, progress).value_or(NearRangeDepths{});
    const double fps = reader.info().fps > 0 ? reader.info().fps : 30.0;
    const double final_distance_m = findFinalStage(o, fps, options);
    findApproachEnd(o, final_distance_m, options);
    if (o.track.empty()) {
        o.status = ObservationStatus::NoHandSeen;
        o.message = o.recording + ": no hand seen in " + std::to_string(o.frame_count) + " frames";
        return o;
    }
    fillApproachLine(o, options);
    for (const auto& h : o.track)
        if (h.near_range_fraction >= options.near_range_warn_share) o.near_range_frames.push_back(h.frame);
    o.near_range_warning = nearRangeWarning(o, options);
    if (setNoResultStatus(o, options)) return o;
    findContactCandidates(reader, observer, scene, near, o, options);
    return o;
}

nlohmann::json observationToJson(const Observation& o) {
    auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
    nlohmann::json track = nlohmann::json::array(), distance = nlohmann::json::array(), read = nlohmann::json::array(),
                   area = nlohmann::json::array(), near_range = nlohmann::json::array(),
                   near_depth = nlohmann::json::array();
    for (const auto& h : o.track) {
        track.push_back({h.frame, h.centroid_W.x(), h.centroid_W.y(), h.centroid_W.z()});
        read.push_back({h.frame, h.read_fraction});
        near_range.push_back({h.frame, h.near_range_fraction});
        if (h.near_range_depth_m > 0) near_depth.push_back({h.frame, h.near_range_depth_m});
        area.push_back({h.frame, h.area_m2});
        distance.push_back(
            {h.frame, std::isfinite(h.object_distance_m) ? nlohmann::json(h.object_distance_m) : nlohmann::json()});
    }
    nlohmann::json j = {
        {"format", "grasp-studio-observation"},
        {"version", 1},
        {"status", statusName(o.status)},
        {"recording", o.recording},
        {"frame_count", o.frame_count},
        {"reference_frame", o.reference_frame},
        {"approach_end_frame", o.approach_end_frame >= 0 ? nlohmann::json(o.approach_end_frame) : nlohmann::json()},
        {"approach_end_by",
         o.approach_end_by_operator ? "operator" : (o.approach_end_by_hand_model ? "hand model" : "distance")},
        {"hidden_offset_m", o.hidden_offset_m},
        {"hand_read_fraction", read},
        {"hand_near_range_fraction", near_range},
        {"hand_near_range_frames", o.near_range_frames},
        {"hand_near_range_depth_m", near_depth},
        {"near_range_profile_frame",
         o.near_range_profile_frame >= 0 ? nlohmann::json(o.near_range_profile_frame) : nlohmann::json()},
        {"hand_area_m2", area},
        {"final_grasp_frames", o.final_begin >= 0 ? nlohmann::json({o.final_begin, o.final_end}) : nlohmann::json()},
        {"hand_track_W", track},
        {"hand_object_distance_m", distance},
        {"approach_group", o.approach_group.empty() ? nlohmann::json() : nlohmann::json(o.approach_group)},
        {"approach_line_frames", o.approach_line_frames},
        {"approach_track_reliable", !o.approach_track_unreliable},
        {"roi", nullptr},
        {"hlac", nullptr},
        {"recognition", nullptr},
        {"contact_candidates",
         o.contact_count > 0
             ? nlohmann::json({{"count", o.contact_count},
                               {"min_W", vec(o.contact_min_W)},
                               {"max_W", vec(o.contact_max_W)},
                               {"rule", o.contacts_nearest_hand ? "nearest the hand" : "hidden"}})
             : nlohmann::json({{"count", 0}, {"min_W", nullptr}, {"max_W", nullptr}, {"rule", nullptr}})},
        {"table_plane_W", {{"normal", vec(o.table_W.normal)}, {"offset", o.table_W.offset}}},
        {"object_W", {{"points", o.object_points}, {"min_W", vec(o.object_min_W)}, {"max_W", vec(o.object_max_W)}}},
        {"X_WO", nullptr},
    };
    if (o.status != ObservationStatus::Ok) j["message"] = o.message;
    j["warnings"] = o.near_range_warning.empty() ? nlohmann::json::array()
                                                 : nlohmann::json::array({o.near_range_warning});
    return j;
}

}  // namespace grasp::perception
