#include "perception/observer.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <nanoflann.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"
#include "grasp/grasp_types.h"
#include "perception/near_range_depth.h"

namespace grasp::perception {
namespace {

struct PointsAdaptor {
    const std::vector<Eigen::Vector3f>* points;
    size_t kdtree_get_point_count() const { return points->size(); }
    float kdtree_get_pt(size_t i, size_t dim) const { return (*points)[i][static_cast<int>(dim)]; }
    template <class Box>
    bool kdtree_get_bbox(Box&) const { return false; }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, PointsAdaptor>, PointsAdaptor, 3>;

// Distance from p to an axis-aligned box (0 inside).
float boxDistance(const Eigen::Vector3f& p, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
    return (lo - p).cwiseMax(p - hi).cwiseMax(0.0f).norm();
}

// Hand mask values while a frame is examined: a reading, skin waiting for a depth, skin put nearer
// than the sensor's range.
constexpr std::uint8_t kRead = 255, kFill = 128, kNearRange = 192;

// Where skin nearer than the sensor's range is put when nothing better is known: 1 cm inside it.
float justInsideRange(const ObserveOptions& options) { return static_cast<float>(options.sensor_min_range_m - 0.01); }

}  // namespace

struct FrameObserver::Impl {
    std::vector<Eigen::Vector3f> distance_points;
    PointsAdaptor adaptor;
    std::unique_ptr<KdTree> tree;
    Eigen::Vector3f object_lo, object_hi;
    std::vector<float> ray_x, ray_y;   // (u - cx) / fx, (v - cy) / fy
    std::vector<int> cand_pixel;       // this frame's candidate pixels and their points in W
    std::vector<Eigen::Vector3f> cand_W;
    std::vector<FrameObserver::Depth> cand_depth;  // ... and where each one's depth came from
    std::vector<int> fill_pixel;       // skin pixels without a usable reading
    std::vector<int> unread_pixel;     // ... of them, those in blobs without enough readings
    cv::Mat known, distance, nearest;  // for their depth: the nearest pixel with a reading
    std::vector<float> nearest_z;
    cv::Mat labels, stats, centroids;
    cv::Rect object_roi;               // the reference object's pixels' bounding box, with a margin
    cv::Mat object_depth_mm;           // the reference depth at the object's pixels, 0 elsewhere
    cv::Mat near_roi;  // the hand mask, dilated, over the object's ROI
};

const std::vector<int>& FrameObserver::handPixels() const { return impl_->cand_pixel; }
const std::vector<Eigen::Vector3f>& FrameObserver::handPointsW() const { return impl_->cand_W; }
const std::vector<FrameObserver::Depth>& FrameObserver::handPixelDepths() const { return impl_->cand_depth; }

FrameObserver::FrameObserver(const SceneModel& scene, const ObserveOptions& options)
    : scene_(scene), options_(options), impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    // The hand's distance is to the object's seen surface and to what it hides below that.
    m.distance_points = scene_.object_points_W;
    m.distance_points.insert(m.distance_points.end(), scene_.object_hidden_W.begin(), scene_.object_hidden_W.end());
    m.adaptor.points = &m.distance_points;
    m.tree = std::make_unique<KdTree>(3, m.adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    m.tree->buildIndex();
    m.object_lo = scene_.object_min_W.cast<float>();
    m.object_hi = scene_.object_max_W.cast<float>();
    for (const auto& p : scene_.object_hidden_W) {
        m.object_lo = m.object_lo.cwiseMin(p);
        m.object_hi = m.object_hi.cwiseMax(p);
    }
    const auto& K = scene_.info.intrinsics;
    m.ray_x.resize(K.width);
    m.ray_y.resize(K.height);
    for (int u = 0; u < K.width; ++u) m.ray_x[u] = static_cast<float>((u - K.cx) / K.fx);
    for (int v = 0; v < K.height; ++v) m.ray_y[v] = static_cast<float>((v - K.cy) / K.fy);
    int u0 = K.width, v0 = K.height, u1 = -1, v1 = -1;
    for (int p : scene_.object_pixels) {
        const int u = p % K.width, v = p / K.width;
        u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
    }
    const int pad = options_.hidden_near_px + 1;
    m.object_roi = cv::Rect(cv::Point(u0 - pad, v0 - pad), cv::Point(u1 + pad + 1, v1 + pad + 1)) &
                   cv::Rect(0, 0, K.width, K.height);
    mask_ = cv::Mat::zeros(K.height, K.width, CV_8UC1);
    m.object_depth_mm = cv::Mat::zeros(K.height, K.width, CV_16UC1);
    for (int p : scene_.object_pixels)
        reinterpret_cast<std::uint16_t*>(m.object_depth_mm.data)[p] =
            reinterpret_cast<const std::uint16_t*>(scene_.reference_depth_mm.data)[p];
}

FrameObserver::~FrameObserver() = default;

HandObservation FrameObserver::observe(const rgbd::RgbdFrame& frame, std::vector<std::uint8_t>* hidden,
                                       double near_range_depth_m) {
    Impl& m = *impl_;
    const auto& info = scene_.info;
    const auto& K = info.intrinsics;
    const std::string where = "frame " + std::to_string(frame.index);
    if (frame.depth_mm.type() != CV_16UC1 || frame.depth_mm.cols != K.width || frame.depth_mm.rows != K.height)
        throw InputError(where + ": depth must be 16-bit, " + std::to_string(K.width) + "x" + std::to_string(K.height));
    if (frame.color.type() != CV_8UC3 || frame.color.size() != frame.depth_mm.size())
        throw InputError(where + ": colour must be 8-bit BGR of the depth's size");

    HandObservation h;
    h.frame = frame.index;
    const Eigen::Matrix3f R = info.X_WC.linear().cast<float>();
    const Eigen::Vector3f t = info.X_WC.translation().cast<float>();
    const Eigen::Vector3f lo = options_.scene.work_area.min_W.cast<float>(),
                          hi = options_.scene.work_area.max_W.cast<float>();
    const Eigen::Vector3f n = scene_.table_W.normal.cast<float>();
    const float d0 = static_cast<float>(scene_.table_W.offset) - static_cast<float>(options_.hand_min_height_m);
    const float unit = static_cast<float>(info.depth_unit_m);

    // Candidates with a reading: in front of the reference (or new where it had none), skin, in the
    // work area, above the table. Skin with no usable reading (none, or not in front of the
    // reference) where the reference was not skin is kept aside: the Kinect loses thin fingers,
    // grazing skin and anything nearer than its 0.5 m minimum range, and a finger resting on the
    // object is within the change threshold of its surface. It counts only as part of a blob with
    // readings, and takes the depth of the nearest hand pixel with one.
    m.cand_pixel.clear();
    m.cand_W.clear();
    m.fill_pixel.clear();
    mask_.setTo(0);
    // A reading in front of the reference, inside the work area and above the table: its point in W.
    auto handPoint = [&](int u, int v, std::uint16_t d, std::uint16_t limit) -> std::optional<Eigen::Vector3f> {
        if (!d || (limit && d >= limit)) return std::nullopt;
        const float z = unit * d;
        const Eigen::Vector3f p = R * Eigen::Vector3f(m.ray_x[u] * z, m.ray_y[v] * z, z) + t;
        if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any() || n.dot(p) + d0 < 0) return std::nullopt;
        return p;
    };
    int u_min = K.width, v_min = K.height, u_max = -1, v_max = -1;
    for (int v = 0; v < K.height; ++v) {
        const auto* depth = frame.depth_mm.ptr<std::uint16_t>(v);
        const auto* limit = scene_.front_limit_mm.ptr<std::uint16_t>(v);
        const auto* color = frame.color.ptr<cv::Vec3b>(v);
        auto* mask = mask_.ptr<std::uint8_t>(v);
        for (int u = 0; u < K.width; ++u) {
            const std::uint16_t d = depth[u];
            if (!d || (limit[u] && d >= limit[u])) continue;
            if (!options_.scene.skin(color[u][0], color[u][1], color[u][2])) continue;
            const auto p = handPoint(u, v, d, limit[u]);
            if (!p) continue;
            mask[u] = kRead;
            m.cand_pixel.push_back(v * K.width + u);
            m.cand_W.push_back(*p);
            u_min = std::min(u_min, u), u_max = std::max(u_max, u), v_min = std::min(v_min, v), v_max = std::max(v_max, v);
        }
    }

    if (!m.cand_pixel.empty()) {
        // Connected blobs (8-connected) of both kinds, in the bounding box of the candidates with a
        // reading grown by a margin (a hand nearer than the minimum range shows only its far edge).
        const int pad = options_.fill_margin_px;
        const cv::Rect image(0, 0, K.width, K.height);
        cv::Rect roi = cv::Rect(cv::Point(u_min - pad, v_min - pad), cv::Point(u_max + pad + 1, v_max + pad + 1)) & image;
        // Only here, around the hand, is skin without a reading looked for (it costs a colour test
        // per pixel). Where that skin runs on out of the box, the box grows on that side: a hand
        // nearer than the sensor's range shows readings on one edge only (bottle 1 entering the
        // view: three fingers beyond the margin were left out, and its centroid lay 3-4 cm off). A
        // finger crossing a side leaves many pixels on it, the colour rule's scattered misses on
        // the table a few.
        std::vector<cv::Rect> areas{roi};
        for (int grown = 0;; ++grown) {
            for (const cv::Rect& area : areas)
                for (int v = area.y; v < area.y + area.height; ++v) {
                    const auto* depth = frame.depth_mm.ptr<std::uint16_t>(v);
                    const auto* limit = scene_.front_limit_mm.ptr<std::uint16_t>(v);
                    const auto* ref_skin = scene_.reference_skin.ptr<std::uint8_t>(v);
                    const auto* color = frame.color.ptr<cv::Vec3b>(v);
                    auto* mask = mask_.ptr<std::uint8_t>(v);
                    for (int u = area.x; u < area.x + area.width; ++u) {
                        const std::uint16_t d = depth[u];
                        if ((d && (!limit[u] || d < limit[u])) || ref_skin[u]) continue;
                        if (!options_.scene.skin(color[u][0], color[u][1], color[u][2])) continue;
                        mask[u] = kFill;
                        m.fill_pixel.push_back(v * K.width + u);
                    }
                }
            if (grown == options_.fill_grow_steps) break;
            int left = 0, right = 0, top = 0, bottom = 0;
            for (int p : m.fill_pixel) {
                const int u = p % K.width, v = p / K.width;
                left += u < roi.x + 2, right += u >= roi.x + roi.width - 2;
                top += v < roi.y + 2, bottom += v >= roi.y + roi.height - 2;
            }
            const int enough = options_.fill_grow_min_pixels;
            const cv::Rect next =
                cv::Rect(cv::Point(roi.x - (left >= enough ? pad : 0), roi.y - (top >= enough ? pad : 0)),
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
        // Shaded skin at the hand's edge: a finger's side turned from the light, on a dark hand
        // most of all, keeps the hue of skin but falls under the rule's chroma, and that edge is
        // where the hand comes closest to an object beside it (the demo's dish 6: the dark hand's
        // fingertips at the rim). Grown from the hand, a few pixels at most, with a relaxed chroma.
        if (options_.shaded_skin_grow_px > 0) {
            SkinRule shaded = options_.scene.skin;
            shaded.chroma_min = options_.shaded_skin_chroma_min;
            std::vector<int> front, next;
            for (int v = roi.y; v < roi.y + roi.height; ++v)
                for (int u = roi.x; u < roi.x + roi.width; ++u)
                    if (mask_.at<std::uint8_t>(v, u)) front.push_back(v * K.width + u);
            for (int step = 0; step < options_.shaded_skin_grow_px && !front.empty(); ++step) {
                next.clear();
                for (int p0 : front) {
                    const int u0 = p0 % K.width, v0 = p0 / K.width;
                    for (int dv = -1; dv <= 1; ++dv)
                        for (int du = -1; du <= 1; ++du) {
                            const int u = u0 + du, v = v0 + dv;
                            if (!roi.contains(cv::Point(u, v))) continue;
                            const int p = v * K.width + u;
                            if (mask_.data[p]) continue;
                            const cv::Vec3b c = frame.color.at<cv::Vec3b>(v, u);
                            if (!shaded(c[0], c[1], c[2])) continue;
                            const std::uint16_t d = frame.depth_mm.at<std::uint16_t>(v, u);
                            const std::uint16_t limit = scene_.front_limit_mm.at<std::uint16_t>(v, u);
                            if (d && (!limit || d < limit)) {
                                const auto q = handPoint(u, v, d, limit);
                                if (!q) continue;
                                mask_.data[p] = kRead;
                                m.cand_pixel.push_back(p);
                                m.cand_W.push_back(*q);
                            } else {
                                if (scene_.reference_skin.at<std::uint8_t>(v, u)) continue;
                                mask_.data[p] = kFill;
                                m.fill_pixel.push_back(p);
                            }
                            next.push_back(p);
                        }
                }
                std::swap(front, next);
            }
        }
        cv::Mat mask_roi = mask_(roi);
        const int count = cv::connectedComponentsWithStats(mask_roi, m.labels, m.stats, m.centroids, 8, CV_32S);
        std::vector<int> read(count, 0);
        for (int p : m.cand_pixel) ++read[m.labels.at<int>(p / K.width - roi.y, p % K.width - roi.x)];

        // Depth for the pixels without one: that of the nearest pixel with a reading, in a blob that
        // has enough of them.
        m.nearest_z.clear();
        if (!m.fill_pixel.empty()) {
            m.known.create(roi.size(), CV_8UC1);
            m.known.setTo(255);
            for (int p : m.cand_pixel) m.known.at<std::uint8_t>(p / K.width - roi.y, p % K.width - roi.x) = 0;
            cv::distanceTransform(m.known, m.distance, m.nearest, cv::DIST_L1, 3, cv::DIST_LABEL_PIXEL);
            // DIST_LABEL_PIXEL numbers the zero pixels in scan order.
            m.nearest_z.push_back(0.0f);
            for (int v = 0; v < roi.height; ++v) {
                const auto* k = m.known.ptr<std::uint8_t>(v);
                for (int u = 0; u < roi.width; ++u)
                    if (!k[u]) m.nearest_z.push_back(unit * frame.depth_mm.at<std::uint16_t>(v + roi.y, u + roi.x));
            }
        }
        const float near_readings = static_cast<float>(options_.sensor_min_range_m + options_.near_range_band_m);
        const float too_near = justInsideRange(options_);
        const float near_depth = near_range_depth_m > 0 ? std::min(too_near, static_cast<float>(near_range_depth_m)) : too_near;
        // A skin point at depth z joins the hand unless it would lie behind the reference's surface
        // there (the neighbour belongs to another part of the hand) or outside the work area.
        auto placeFill = [&](int p, float z, bool near_range) {
            const int u = p % K.width, v = p / K.width;
            const std::uint16_t r = scene_.reference_depth_mm.at<std::uint16_t>(v, u);
            const Eigen::Vector3f q = R * Eigen::Vector3f(m.ray_x[u] * z, m.ray_y[v] * z, z) + t;
            if ((r && z >= unit * r) || (q.array() < lo.array()).any() || (q.array() > hi.array()).any() || n.dot(q) + d0 < 0) {
                mask_.data[p] = 0;
                return;
            }
            mask_.data[p] = near_range ? kNearRange : kRead;
            m.cand_pixel.push_back(p);
            m.cand_W.push_back(q);
        };
        m.unread_pixel.clear();
        for (int p : m.fill_pixel) {
            const int u = p % K.width, v = p / K.width;
            const int l = m.labels.at<int>(v - roi.y, u - roi.x);
            if (read[l] < options_.min_read_pixels) {
                mask_.data[p] = 0;
                if (options_.near_range_join_px > 0) m.unread_pixel.push_back(p);
                continue;
            }
            float z = m.nearest_z[m.nearest.at<int>(v - roi.y, u - roi.x)];
            // Deep inside skin without readings whose nearest readings are near the sensor's minimum
            // range, the skin is nearer than that range: a projector shadow or a mixed edge is a few
            // pixels wide. It is put just inside the range instead of at the far readings beside it
            // (bottle 1's fingers, raised towards the camera, and the kettle's wrist came out 3-8 cm
            // too deep, and so too close to the object).
            bool near_range = false;
            if (z < near_readings && m.distance.at<float>(v - roi.y, u - roi.x) > options_.deep_unread_px) {
                near_range = true;
                z = std::min(z, near_depth);
            }
            placeFill(p, z, near_range);
        }
        // With near_range_join_px, skin without a single reading beside skin nearer than the range
        // is nearer than the range too: fingers raised towards the camera, each its own blob in the
        // mask. Joined finger by finger, each within near_range_join_px of one joined before.
        if (options_.near_range_join_px > 0 && !m.unread_pixel.empty()) {
            const int k = 2 * options_.near_range_join_px + 1;
            const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k));
            std::vector<std::uint8_t> joined(count, 0);
            for (bool grew = true; grew;) {
                grew = false;
                cv::Mat near_roi = mask_(roi) == kNearRange, reach;
                if (cv::countNonZero(near_roi) == 0) break;
                cv::dilate(near_roi, reach, kernel);
                std::vector<std::uint8_t> touches(count, 0);
                for (int p : m.unread_pixel) {
                    const int u = p % K.width - roi.x, v = p / K.width - roi.y;
                    if (reach.at<std::uint8_t>(v, u)) touches[m.labels.at<int>(v, u)] = 1;
                }
                for (int p : m.unread_pixel) {
                    const int l = m.labels.at<int>(p / K.width - roi.y, p % K.width - roi.x);
                    if (!touches[l] || joined[l]) continue;
                    placeFill(p, near_depth, true);
                    grew = true;
                }
                for (int l = 0; l < count; ++l) joined[l] |= touches[l];
            }
        }

        std::vector<Eigen::Vector3d> sum(count, Eigen::Vector3d::Zero());
        std::vector<int> members(count, 0);
        for (size_t i = 0; i < m.cand_pixel.size(); ++i) {
            const int l = m.labels.at<int>(m.cand_pixel[i] / K.width - roi.y, m.cand_pixel[i] % K.width - roi.x);
            sum[l] += m.cand_W[i].cast<double>();
            ++members[l];
        }
        int largest = 0;
        for (int l = 1; l < count; ++l)
            if (members[l] > members[largest] || largest == 0) largest = l;
        std::vector<std::uint8_t> keep(count, 0);
        if (largest > 0 && members[largest] >= options_.min_blob_pixels) {
            const Eigen::Vector3d c = sum[largest] / members[largest];
            for (int l = 1; l < count; ++l)
                keep[l] = members[l] >= options_.min_blob_pixels && (sum[l] / members[l] - c).norm() <= options_.blob_join_m;
        }
        // Keep the chosen blobs' points; clear the rest from the mask.
        size_t w = 0;
        for (size_t i = 0; i < m.cand_pixel.size(); ++i) {
            const int u = m.cand_pixel[i] % K.width - roi.x, v = m.cand_pixel[i] / K.width - roi.y;
            if (keep[m.labels.at<int>(v, u)]) {
                m.cand_pixel[w] = m.cand_pixel[i];
                m.cand_W[w++] = m.cand_W[i];
            } else {
                mask_.data[m.cand_pixel[i]] = 0;
            }
        }
        m.cand_pixel.resize(w);
        m.cand_W.resize(w);

        // Hand/forearm separation: a skin region longer than a hand is cut at hand length from its
        // end nearest the object.
        if (w >= 2) {
            Eigen::Vector3f mean = Eigen::Vector3f::Zero();
            for (const auto& p : m.cand_W) mean += p;
            mean /= static_cast<float>(w);
            Eigen::Matrix3f cov = Eigen::Matrix3f::Zero();
            for (const auto& p : m.cand_W) cov += (p - mean) * (p - mean).transpose();
            const Eigen::Vector3f axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3f>(cov).eigenvectors().col(2);
            float s_min = 1e9f, s_max = -1e9f;
            for (const auto& p : m.cand_W) s_min = std::min(s_min, axis.dot(p - mean)), s_max = std::max(s_max, axis.dot(p - mean));
            const float L = static_cast<float>(options_.max_hand_length_m);
            if (s_max - s_min > L) {
                const Eigen::Vector3f oc = 0.5f * (m.object_lo + m.object_hi);
                const bool from_max = axis.dot(oc - mean) > 0;  // the end nearer the object
                size_t k = 0;
                for (size_t i = 0; i < w; ++i) {
                    const float s = axis.dot(m.cand_W[i] - mean);
                    if (from_max ? s >= s_max - L : s <= s_min + L) {
                        m.cand_pixel[k] = m.cand_pixel[i];
                        m.cand_W[k++] = m.cand_W[i];
                    } else {
                        mask_.data[m.cand_pixel[i]] = 0;
                    }
                }
                m.cand_pixel.resize(k);
                m.cand_W.resize(k);
            }
        }
    }

    h.pixels = static_cast<int>(m.cand_W.size());
    m.cand_depth.assign(m.cand_pixel.size(), Depth::Neighbour);
    if (h.pixels >= options_.min_hand_pixels) {
        h.seen = true;
        int read = 0, near_range = 0;
        for (size_t i = 0; i < m.cand_pixel.size(); ++i) {
            const int p = m.cand_pixel[i];
            const std::uint16_t d = reinterpret_cast<const std::uint16_t*>(frame.depth_mm.data)[p];
            const std::uint16_t limit = reinterpret_cast<const std::uint16_t*>(scene_.front_limit_mm.data)[p];
            if (d && (!limit || d < limit)) {
                ++read;
                m.cand_depth[i] = Depth::Reading;
            }
            if (mask_.data[p] == kNearRange) {
                ++near_range;
                m.cand_depth[i] = Depth::NearRange;
                mask_.data[p] = kRead;
            }
        }
        h.read_fraction = static_cast<double>(read) / h.pixels;
        h.near_range_fraction = static_cast<double>(near_range) / h.pixels;
        if (near_range > 0 && near_range_depth_m > 0) h.near_range_depth_m = std::min<double>(justInsideRange(options_), near_range_depth_m);
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        // Within a few pixels of the image's border: the rows and columns there back-project out of
        // the work area or have no reading, so a hand reaching them is cut by the edge of the view.
        const int edge = options_.view_edge_px;
        for (int p : m.cand_pixel) {
            const int u = p % K.width, v = p / K.width;
            if (u < edge || v < edge || u >= K.width - edge || v >= K.height - edge) {
                h.at_view_edge = true;
                break;
            }
        }
        const Eigen::RowVector3f depth_axis = R.col(2).transpose();  // camera z of a point in W
        const double pixel_area = 1.0 / (K.fx * K.fy);  // a pixel's footprint at depth z is z^2 times this
        for (const auto& p : m.cand_W) {
            c += p.cast<double>();
            const double z = depth_axis * (p - t);
            h.area_m2 += z * z * pixel_area;
        }
        h.centroid_W = c / h.pixels;
        // Closest distance to the object: skip points whose distance to the object's box already
        // exceeds the best found; at most max_distance_queries points, evenly strided.
        // The camera sees the hand's near side. Where the hand lies in front of the object, its far
        // side, about a finger's thickness further along the ray, is what comes closest (from above,
        // the back of the hand is all there is to see), so there the gap along the ray less that
        // thickness bounds the distance too.
        const size_t stride = std::max<size_t>(1, m.cand_W.size() / std::max(1, options_.max_distance_queries));
        const float thickness = static_cast<float>(options_.hand_thickness_m);
        float best_sq = std::numeric_limits<float>::infinity();
        for (size_t i = 0; i < m.cand_W.size(); i += stride) {
            const int pixel = m.cand_pixel[i];
            if (const std::uint16_t z_object = reinterpret_cast<const std::uint16_t*>(m.object_depth_mm.data)[pixel]) {
                const float ray = std::sqrt(1.0f + m.ray_x[pixel % K.width] * m.ray_x[pixel % K.width] +
                                            m.ray_y[pixel / K.width] * m.ray_y[pixel / K.width]);
                const float gap = (unit * z_object - depth_axis * (m.cand_W[i] - t)) * ray - thickness;
                best_sq = std::min(best_sq, std::max(0.0f, gap) * std::max(0.0f, gap));
            }
            const float bd = boxDistance(m.cand_W[i], m.object_lo, m.object_hi);
            if (bd * bd >= best_sq) continue;
            unsigned int index = 0;
            float dist_sq = 0;
            m.tree->knnSearch(m.cand_W[i].data(), 1, &index, &dist_sq);
            best_sq = std::min(best_sq, dist_sq);
        }
        h.object_distance_m = std::sqrt(static_cast<double>(best_sq));
    } else {
        mask_.setTo(0);
        m.cand_W.clear();
        m.cand_pixel.clear();
    }

    if (hidden) markHidden(frame, *hidden);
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
    // Only the hand counts: where the sleeve hides the object, nothing touches it (box 9's wrist,
    // turned under the sleeve, put the sleeve's edge over the box's far edge and its width 7-13 mm
    // over the truth's).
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
        const std::uint16_t depth = frame.depth_mm.at<std::uint16_t>(v, u), limit = scene_.front_limit_mm.at<std::uint16_t>(v, u);
        const bool in_front = limit && depth && depth < limit && !(colour && sleeveColoured(frame.color.at<cv::Vec3b>(v, u)));
        if (depth != 0 && !in_front) return 0;
        return !reference_colour || colourDifference(frame.color.at<cv::Vec3b>(v, u), scene_.reference_color.at<cv::Vec3b>(v, u)) >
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
    const auto placed = std::count_if(o.track.begin(), o.track.end(), [](const HandObservation& h) { return h.near_range_depth_m > 0; });
    if (placed > 0)
        msg << " (placed in " << placed << " of them by the hand's depth profile in frame " << o.near_range_profile_frame
            << "), so its track and distance there may be a centimetre or more off";
    else
        msg << ", so its track and distance there may be centimetres off";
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
    // it: entering from below the image (a dish near the robot), its visible centroid moved with
    // what came into sight, 6 cm sideways while the wrist went straight. (A hand in full view may
    // show half its resting area as it turns: the mug's, coming in from the side.)
    const double resting_area = restingMedian(o, &HandObservation::area_m2);
    auto inFullView = [&](const HandObservation& h) {
        return !h.at_view_edge || h.area_m2 >= options.full_view_area_share * resting_area;
    };
    auto lineFrame = [&](const HandObservation& h) { return o.reliable(h) && inFullView(h); };
    o.approach_line_frames.clear();
    o.approach_group.clear();
    for (const auto& h : o.track)
        if (lineFrame(h) && (o.approach_end_frame < 0 || h.frame <= o.approach_end_frame)) o.approach_line_frames.push_back(h.frame);
    o.approach_track_unreliable = static_cast<int>(o.approach_line_frames.size()) < options.min_line_frames;
    if (o.approach_track_unreliable && o.final_begin >= 0)
        for (const auto& h : o.track)
            if (lineFrame(h) && h.frame > o.approach_end_frame && h.frame <= o.final_begin) o.approach_line_frames.push_back(h.frame);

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
    return {h.frame, h.pixels, static_cast<int>(std::count(kinds.begin(), kinds.end(), FrameObserver::Depth::NearRange)),
            handCameraDepths(observer, X_CW, true)};
}

// Depths for the skin put nearer than the range in the frames the operator is warned of, from the
// depth profile of the hand in its best-read frame among the others (near_range_depth.h). Sets
// o.near_range_profile_frame where any frame takes one.
std::map<int, double> nearRangeDepths(const rgbd::RecordingReader& reader, FrameObserver& observer, Observation& o,
                                      const std::vector<NearRangeFrame>& warned, const Eigen::Isometry3f& X_CW,
                                      const ObserveOptions& options) {
    std::map<int, double> depths;
    // As for the warning: in fewer frames, a dropout can look the same (a dish 3's one such frame, its
    // hand entering at 0.51 m, came out 1.5 cm further off).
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
        if (const auto z = nearRangeDepth(profile, f.read_m, f.pixels, f.near_range, justInsideRange(options))) depths[f.frame] = *z;
    if (!depths.empty()) o.near_range_profile_frame = profile_frame;
    return depths;
}

}  // namespace

Observation observeRecording(const std::filesystem::path& recording, const ObserveOptions& options,
                             const rgbd::ProgressFn& progress) {
    const rgbd::RecordingReader reader(recording);
    checkRecordingGeometry(reader.info(), recording.string());
    const int reference = options.reference_frame ? *options.reference_frame : chooseReferenceFrame(reader, options.scene);
    const SceneModel scene = buildSceneModel(reader, reference, options.scene);
    FrameObserver observer(scene, options);

    Observation o;
    o.recording = recording.string();
    o.frame_count = reader.frameCount();
    o.reference_frame = reference;
    o.table_W = scene.table_W;
    o.object_min_W = scene.object_min_W;
    o.object_max_W = scene.object_max_W;
    o.object_points = static_cast<int>(scene.object_points_W.size());

    // Every frame's hand, in one pass.
    const int frames = reader.frameCount();
    const Eigen::Isometry3f X_CW = reader.info().X_WC.inverse().cast<float>();
    std::vector<NearRangeFrame> warned;
    bool cancelled = false;
    for (int i = 0; i < frames && !cancelled; ++i) {
        const HandObservation h = observer.observe(reader.readFrame(i));
        if (h.seen) o.track.push_back(h);
        if (h.seen && h.near_range_fraction >= options.near_range_warn_share) warned.push_back(nearRangeFrame(observer, h, X_CW));
        cancelled = progress && !progress(i + 1, frames);
    }
    // Once the whole recording is seen, the frames whose hand came nearer than the range again, with
    // their unread skin placed by the hand's depth profile: the stages and the approach end then
    // judge its distance by that depth too.
    const std::map<int, double> near_depths = cancelled ? std::map<int, double>{} : nearRangeDepths(reader, observer, o, warned, X_CW, options);
    auto nearDepth = [&](int frame) {
        const auto it = near_depths.find(frame);
        return it == near_depths.end() ? 0.0 : it->second;
    };
    for (auto& h : o.track)
        if (const double z = nearDepth(h.frame); z > 0)
            if (const HandObservation again = observer.observe(reader.readFrame(h.frame), nullptr, z); again.seen) h = again;

    // The final grasp stage: the longest run of still frames with the hand at the object; candidates
    // are judged over its last contact_window frames (below). Runs are found before the approach end
    // is known (that needs the stage).
    const double fps = reader.info().fps > 0 ? reader.info().fps : 30.0;
    const double at_object_m = options.contact_distance_m + options.max_hidden_offset_m;
    const size_t baseline = static_cast<size_t>(std::max(1, options.still_baseline_frames));
    std::vector<double> run_distances;
    int run_begin = -1, run_length = 0, best_length = 0;
    double final_distance = 0.0;
    auto closeRun = [&](int last_frame) {
        if (run_length >= options.still_frames && run_length > best_length) {
            std::nth_element(run_distances.begin(), run_distances.begin() + run_distances.size() / 2, run_distances.end());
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
                still = (h.centroid_W - back.centroid_W).norm() * fps / static_cast<double>(baseline) < options.still_speed_mps;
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

    // The approach end. A grasping hand touches the object, so whatever distance the camera still
    // measures in the final stage is the part of the hand it cannot see (from above: the fingers
    // under the back of the hand); the threshold grows by that much.
    o.hidden_offset_m = o.final_begin >= 0 ? std::min(final_distance, options.max_hidden_offset_m) : 0.0;
    o.contact_distance_m = options.contact_distance_m;
    const double threshold = o.approachThreshold();
    // Frames whose hand has its own readings about as much as the resting hand's are reliable.
    o.min_reliable_read_fraction = options.reliable_read_share * restingMedian(o, &HandObservation::read_fraction);
    auto reliable = [&](const HandObservation& h) { return o.reliable(h); };
    if (options.approach_end_frame) {
        const int end = *options.approach_end_frame;
        const std::string chosen = recording.string() + ": the approach end chosen, frame " + std::to_string(end);
        if (std::none_of(o.track.begin(), o.track.end(), [&](const HandObservation& h) { return h.frame == end; }))
            throw InputError(chosen + ", shows no hand");
        if (o.final_begin >= 0 && end > o.final_begin)
            throw InputError(chosen + ", is after the final grasp stage begins (frame " + std::to_string(o.final_begin) + ")");
        o.approach_end_frame = end;
        o.approach_end_by_operator = true;
    } else {
        for (const auto& h : o.track) {
            if (o.final_begin >= 0 && h.frame > o.final_begin) break;
            if (h.object_distance_m < threshold && reliable(h)) {
                o.approach_end_frame = h.frame;
                break;
            }
        }
        if (o.final_begin >= 0 && o.approach_end_frame < 0) o.approach_end_frame = o.final_begin;
    }
    if (o.track.empty()) {
        o.status = ObservationStatus::NoHandSeen;
        o.message = recording.string() + ": no hand seen in " + std::to_string(o.frame_count) + " frames";
        return o;
    }
    fillApproachLine(o, options);
    for (const auto& h : o.track)
        if (h.near_range_fraction >= options.near_range_warn_share) o.near_range_frames.push_back(h.frame);
    o.near_range_warning = nearRangeWarning(o, options);
    if (o.approach_end_frame < 0) {
        double closest = std::numeric_limits<double>::infinity();
        for (const auto& h : o.track) closest = std::min(closest, h.object_distance_m);
        o.status = ObservationStatus::NeverReached;
        o.message = recording.string() + ": hand never reached the object (closest " +
                    std::to_string(static_cast<int>(std::lround(closest * 1000))) + " mm, threshold " +
                    std::to_string(static_cast<int>(std::lround(options.contact_distance_m * 1000))) + " mm)";
        return o;
    }
    if (o.final_begin < 0) {
        o.status = ObservationStatus::NeverStill;
        o.message = recording.string() + ": hand never came to rest at the object after frame " +
                    std::to_string(o.approach_end_frame);
        return o;
    }
    // The contact candidates: the reference object points, and those of its low surface, hidden in
    // the final stage's last contact_window still frames (its first frame is the one before the
    // hand came to rest).
    std::vector<int> hidden_count(scene.object_pixels.size() + scene.object_low_pixels.size(), 0);
    std::vector<std::uint8_t> hidden;
    const int window_begin = std::max(o.final_begin + 1, o.final_end - options.contact_window + 1);
    for (int f = window_begin; f <= o.final_end; ++f) {
        observer.observe(reader.readFrame(f), &hidden, nearDepth(f));
        for (size_t i = 0; i < hidden.size(); ++i) hidden_count[i] += hidden[i];
    }
    const int window = o.final_end - window_begin + 1;
    const int need = std::max(1, static_cast<int>(std::ceil(options.contact_stable_fraction * window)));
    o.contact_min_W = Eigen::Vector3d::Constant(1e30);
    o.contact_max_W = Eigen::Vector3d::Constant(-1e30);
    const size_t standing = scene.object_points_W.size();
    for (size_t i = 0; i < hidden_count.size(); ++i) {
        if (hidden_count[i] < need) continue;
        ++o.contact_count;
        const Eigen::Vector3d p = (i < standing ? scene.object_points_W[i] : scene.object_low_points_W[i - standing]).cast<double>();
        o.contact_min_W = o.contact_min_W.cwiseMin(p);
        o.contact_max_W = o.contact_max_W.cwiseMax(p);
    }
    if (o.contact_count == 0) o.contact_min_W = o.contact_max_W = Eigen::Vector3d::Zero();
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
        distance.push_back({h.frame, std::isfinite(h.object_distance_m) ? nlohmann::json(h.object_distance_m) : nlohmann::json()});
    }
    nlohmann::json j = {
        {"format", "grasp-studio-observation"},
        {"version", 1},
        {"status", statusName(o.status)},
        {"recording", o.recording},
        {"frame_count", o.frame_count},
        {"reference_frame", o.reference_frame},
        {"approach_end_frame", o.approach_end_frame >= 0 ? nlohmann::json(o.approach_end_frame) : nlohmann::json()},
        {"approach_end_by", o.approach_end_by_operator ? "operator" : (o.approach_end_by_hand_model ? "hand model" : "distance")},
        {"hidden_offset_m", o.hidden_offset_m},
        {"hand_read_fraction", read},
        {"hand_near_range_fraction", near_range},
        {"hand_near_range_frames", o.near_range_frames},
        {"hand_near_range_depth_m", near_depth},
        {"near_range_profile_frame", o.near_range_profile_frame >= 0 ? nlohmann::json(o.near_range_profile_frame) : nlohmann::json()},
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
        {"contact_candidates", o.contact_count > 0
                                   ? nlohmann::json({{"count", o.contact_count}, {"min_W", vec(o.contact_min_W)},
                                                     {"max_W", vec(o.contact_max_W)}})
                                   : nlohmann::json({{"count", 0}, {"min_W", nullptr}, {"max_W", nullptr}})},
        {"table_plane_W", {{"normal", vec(o.table_W.normal)}, {"offset", o.table_W.offset}}},
        {"object_W", {{"points", o.object_points}, {"min_W", vec(o.object_min_W)}, {"max_W", vec(o.object_max_W)}}},
        {"X_WO", nullptr},
    };
    if (o.status != ObservationStatus::Ok) j["message"] = o.message;
    j["warnings"] = o.near_range_warning.empty() ? nlohmann::json::array() : nlohmann::json::array({o.near_range_warning});
    return j;
}

}  // namespace grasp::perception
