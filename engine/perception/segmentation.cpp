#include "perception/segmentation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

#include "core/errors.h"
#include "perception/kinect_noise.h"

namespace grasp::perception {
namespace {

std::int64_t cellKey(int x, int y, int z) {
    return (std::int64_t(x + (1 << 20)) << 42) | (std::int64_t(y + (1 << 20)) << 21) | std::int64_t(z + (1 << 20));
}

// The indices of the finite points inside the crop box.
std::vector<int> cropToWorkArea(const std::vector<Eigen::Vector3f>& points, const SegmentOptions& o) {
    std::vector<int> cropped;
    cropped.reserve(points.size());
    for (size_t i = 0; i < points.size(); ++i) {
        const Eigen::Vector3f& p = points[i];
        if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z())) continue;
        if (o.crop_min && (p.cast<double>().array() < o.crop_min->array()).any()) continue;
        if (o.crop_max && (p.cast<double>().array() > o.crop_max->array()).any()) continue;
        cropped.push_back(static_cast<int>(i));
    }
    return cropped;
}

// The table's band at p: the fixed band, or the sensor's axial noise at p's range where wider.
float tableBand(const Eigen::Vector3f& p, const SegmentOptions& o) {
    const double fixed = o.plane.inlier_distance_m;
    if (o.table_band_k_sigma <= 0.0) return static_cast<float>(fixed);
    const double range = (p.cast<double>() - o.viewpoint).norm();
    return static_cast<float>(std::max(fixed, o.table_band_k_sigma * kinectSigmaZ(range)));
}

// Over an organised cloud: where the surface at point i turns from the plane by less than
// `max_slope` (rise over run along the image's rows and columns, each on the side that stays
// flatter, so that table beside an object's foot is still table). The step grows with the range so
// that the run outweighs the sensor's noise.
struct OrganisedHeights {
    const std::vector<Eigen::Vector3f>& points;
    const std::vector<float>& height;  // NaN: not in the crop
    const Eigen::Vector3f normal;
    const int width, rows;
    const Eigen::Vector3d viewpoint;

    bool valid(int i) const { return !std::isnan(height[i]); }
    // Rise over run towards the neighbour `step` pixels away along (du, dv); {infinity, 0} when
    // there is none.
    std::pair<float, float> slope(int i, int du, int dv, int step) const {
        const std::pair<float, float> none{std::numeric_limits<float>::infinity(), 0.0f};
        const int u = i % width + du * step, v = i / width + dv * step;
        if (u < 0 || v < 0 || u >= width || v >= rows) return none;
        const int q = v * width + u;
        if (!valid(q)) return none;
        const Eigen::Vector3f d = points[q] - points[i];
        const float run = (d - d.dot(normal) * normal).norm();
        return run > 1e-6f ? std::pair{std::abs(height[q] - height[i]) / run, run} : none;
    }
    // The flatter side of the two along one image axis.
    std::pair<float, float> flatterSide(int i, int du, int dv, int step) const {
        const auto a = slope(i, du, dv, step), b = slope(i, -du, -dv, step);
        return a.first <= b.first ? a : b;
    }
    bool flat(int i, float max_slope) const {
        const double sigma = kinectSigmaZ((points[i].cast<double>() - viewpoint).norm());
        for (int step : {2, 4, 8}) {
            const auto rows_side = flatterSide(i, 1, 0, step), columns_side = flatterSide(i, 0, 1, step);
            // Enough run that the noise of the two readings stays well under the slope allowed.
            const float run = std::min(rows_side.second, columns_side.second);
            if (step < 8 && run * max_slope < 3.0 * sigma) continue;
            return std::max(rows_side.first, columns_side.first) < max_slope;
        }
        return false;
    }
};

// Grows the table over the organised cloud from the plane's fixed-band inliers (kLabelTable in
// `s`) through flat points inside the band, then closes its small enclosed holes.
void growTable(const std::vector<Eigen::Vector3f>& points, const std::vector<float>& height, const SegmentOptions& o,
               SceneSegmentation& s) {
    const int width = o.image_width, rows = static_cast<int>(points.size()) / o.image_width;
    const OrganisedHeights grid{points, height, s.plane.normal.cast<float>(), width, rows, o.viewpoint};
    const float max_slope = static_cast<float>(std::tan(o.table_normal_deg * M_PI / 180.0));
    // Each region grown from seeds it reaches, numbered; its size.
    std::vector<int> region(points.size(), -1), sizes;
    for (size_t seed = 0; seed < points.size(); ++seed) {
        if (s.labels[seed] != kLabelTable || region[seed] >= 0 || !grid.flat(static_cast<int>(seed), max_slope))
            continue;
        const int id = static_cast<int>(sizes.size());
        sizes.push_back(1);
        region[seed] = id;
        std::vector<int> stack{static_cast<int>(seed)};
        while (!stack.empty()) {
            const int i = stack.back();
            stack.pop_back();
            const int u = i % width, v = i / width;
            for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
                if (u + du < 0 || v + dv < 0 || u + du >= width || v + dv >= rows) continue;
                const int q = (v + dv) * width + u + du;
                if (region[q] >= 0 || !grid.valid(q) || std::abs(height[q]) >= tableBand(points[q], o)) continue;
                if (!grid.flat(q, max_slope)) continue;
                region[q] = id;
                ++sizes[id];
                stack.push_back(q);
            }
        }
    }
    // The table is the largest region and those nearly as large (objects can cut it in two in the
    // image); a small flat patch inside the band cut off by steep walls is an object's floor (a dish).
    const int largest = sizes.empty() ? 0 : *std::max_element(sizes.begin(), sizes.end());
    std::vector<std::uint8_t> table(points.size(), 0);
    for (size_t i = 0; i < points.size(); ++i)
        table[i] = region[i] >= 0 && sizes[region[i]] >= o.table_min_region_share * largest;
    // Enclosed holes: what is not table, connected (4-neighbours) and touching no image border.
    std::vector<int> component(points.size(), -1);
    for (size_t start = 0; start < points.size(); ++start) {
        if (table[start] || component[start] >= 0) continue;
        std::vector<int> members{static_cast<int>(start)};
        component[start] = static_cast<int>(start);
        bool border = false;
        for (size_t k = 0; k < members.size(); ++k) {
            const int i = members[k], u = i % width, v = i / width;
            border = border || u == 0 || v == 0 || u == width - 1 || v == rows - 1;
            for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
                if (u + du < 0 || v + dv < 0 || u + du >= width || v + dv >= rows) continue;
                const int q = (v + dv) * width + u + du;
                if (table[q] || component[q] >= 0) continue;
                component[q] = static_cast<int>(start);
                members.push_back(q);
            }
        }
        if (border || members.size() > static_cast<size_t>(o.table_hole_px)) continue;
        for (int i : members)
            if (grid.valid(i) && height[i] < o.object_min_height_m) table[i] = 1;
    }
    s.plane_inliers = 0;
    for (size_t i = 0; i < points.size(); ++i) {
        if (s.labels[i] == kLabelTable && !table[i]) s.labels[i] = kLabelOther;
        if (table[i]) s.labels[i] = kLabelTable, ++s.plane_inliers;
    }
}

// Table points, into `s`; object candidates above the plane, returned.
std::vector<int> labelTable(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& cropped,
                            const SegmentOptions& o, SceneSegmentation& s) {
    const Eigen::Vector3f n = s.plane.normal.cast<float>();
    const float d = static_cast<float>(s.plane.offset);
    const bool organised = o.image_width > 0 && points.size() % static_cast<size_t>(o.image_width) == 0;
    std::vector<float> height(organised ? points.size() : 0, std::numeric_limits<float>::quiet_NaN());
    for (int i : cropped) {
        const float h = n.dot(points[i]) + d;
        if (organised) height[i] = h;
        // Organised, the fixed band seeds the table's growth; unorganised, the noise's band is it.
        const float band = organised ? static_cast<float>(o.plane.inlier_distance_m) : tableBand(points[i], o);
        if (std::abs(h) < band) s.labels[i] = kLabelTable, ++s.plane_inliers;
    }
    if (organised) growTable(points, height, o, s);
    std::vector<int> candidates;
    for (int i : cropped)
        if (s.labels[i] != kLabelTable && n.dot(points[i]) + d >= o.object_min_height_m) candidates.push_back(i);
    return candidates;
}

// Clusters: connected occupied cells (26-neighbourhood). Each cluster is its points' indices.
std::vector<std::vector<int>> clusterByCells(const std::vector<Eigen::Vector3f>& points,
                                             const std::vector<int>& candidates, double cell_m) {
    const double inv = 1.0 / cell_m;
    std::unordered_map<std::int64_t, std::vector<int>> cells;
    cells.reserve(candidates.size());
    for (int i : candidates) {
        const Eigen::Vector3f& p = points[i];
        cells[cellKey(int(std::floor(p.x() * inv)), int(std::floor(p.y() * inv)), int(std::floor(p.z() * inv)))]
            .push_back(i);
    }
    std::unordered_map<std::int64_t, int> cell_cluster;
    std::vector<std::vector<int>> clusters;
    for (const auto& [key, members] : cells) {
        if (cell_cluster.count(key)) continue;
        const int c = static_cast<int>(clusters.size());
        clusters.emplace_back();
        std::vector<std::int64_t> stack{key};
        cell_cluster[key] = c;
        while (!stack.empty()) {
            const std::int64_t k = stack.back();
            stack.pop_back();
            const auto& pts = cells.at(k);
            clusters[c].insert(clusters[c].end(), pts.begin(), pts.end());
            const int x = int((k >> 42) & 0x1FFFFF) - (1 << 20), y = int((k >> 21) & 0x1FFFFF) - (1 << 20),
                      z = int(k & 0x1FFFFF) - (1 << 20);
            for (int dx = -1; dx <= 1; ++dx)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dz = -1; dz <= 1; ++dz) {
                        const std::int64_t nk = cellKey(x + dx, y + dy, z + dz);
                        if (cells.count(nk) && !cell_cluster.count(nk)) {
                            cell_cluster[nk] = c;
                            stack.push_back(nk);
                        }
                    }
        }
    }
    return clusters;
}

// The clusters large and low enough to be objects: those that stand on the table (kept) and
// those that float above it, each with its members (pointing into the clusters).
struct ObjectCandidates {
    std::vector<ObjectCluster> kept, floating;
    std::vector<const std::vector<int>*> kept_members, floating_members;
};

ObjectCandidates objectCandidates(const std::vector<Eigen::Vector3f>& points,
                                  const std::vector<std::vector<int>>& clusters, const Plane& plane,
                                  const SegmentOptions& o) {
    ObjectCandidates out;
    for (const auto& members : clusters) {
        if (static_cast<int>(members.size()) < o.min_object_points) continue;
        ObjectCluster c;
        c.points = static_cast<int>(members.size());
        c.min = Eigen::Vector3d::Constant(1e30);
        c.max = Eigen::Vector3d::Constant(-1e30);
        double hmin = 1e30, hmax = -1e30;
        for (int i : members) {
            const Eigen::Vector3d p = points[i].cast<double>();
            c.min = c.min.cwiseMin(p);
            c.max = c.max.cwiseMax(p);
            c.centroid += p;
            const double h = plane.distance(p);
            hmin = std::min(hmin, h);
            hmax = std::max(hmax, h);
        }
        c.centroid /= c.points;
        c.height_m = hmax;
        if (hmax > o.object_max_height_m) continue;
        if (hmin > o.support_gap_m) {
            out.floating.push_back(c);
            out.floating_members.push_back(&members);
            continue;
        }
        out.kept.push_back(c);
        out.kept_members.push_back(&members);
    }
    // With nothing reaching down to the table, what floats over it is an object whose sides the
    // sensor lost (a bottle seen from almost straight above).
    if (out.kept.empty()) {
        out.kept.swap(out.floating);
        out.kept_members.swap(out.floating_members);
    }
    return out;
}

// A part seen apart from its object, its ends hidden or in the sensor's shadow (a kettle's
// handle arching over the lid), joins the object it floats just above; else it is no object.
// Returns, per kept object, the members of the parts it was joined.
std::vector<std::vector<int>> joinFloatingParts(ObjectCandidates& found, const SegmentOptions& o) {
    std::vector<ObjectCluster>& kept = found.kept;
    const std::vector<ObjectCluster>& floating = found.floating;
    std::vector<std::vector<int>> joined(kept.size());
    for (size_t f = 0; f < floating.size(); ++f) {
        for (size_t k = 0; k < kept.size(); ++k) {
            const double gap =
                (kept[k].min - floating[f].max).cwiseMax(floating[f].min - kept[k].max).cwiseMax(0.0).norm();
            if (gap > o.attach_gap_m) continue;
            ObjectCluster& c = kept[k];
            c.centroid = (c.centroid * c.points + floating[f].centroid * floating[f].points) /
                         (c.points + floating[f].points);
            c.points += floating[f].points;
            c.min = c.min.cwiseMin(floating[f].min);
            c.max = c.max.cwiseMax(floating[f].max);
            c.height_m = std::max(c.height_m, floating[f].height_m);
            joined[k].insert(joined[k].end(), found.floating_members[f]->begin(), found.floating_members[f]->end());
            break;
        }
    }
    return joined;
}

// The objects, largest first, numbered from 1, into `s` with their points' labels.
void addObjectsBySize(const ObjectCandidates& found, const std::vector<std::vector<int>>& joined,
                      SceneSegmentation& s) {
    const std::vector<ObjectCluster>& kept = found.kept;
    std::vector<size_t> order(kept.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return kept[a].points > kept[b].points; });
    for (size_t r = 0; r < order.size(); ++r) {
        ObjectCluster c = kept[order[r]];
        c.id = static_cast<int>(r) + 1;
        for (int i : *found.kept_members[order[r]]) s.labels[i] = objectLabel(c.id);
        for (int i : joined[order[r]]) s.labels[i] = objectLabel(c.id);
        s.objects.push_back(c);
    }
}

}  // namespace

SceneSegmentation segmentScene(const std::vector<Eigen::Vector3f>& points, const SegmentOptions& o,
                               const std::string& where) {
    SceneSegmentation s;
    s.labels.assign(points.size(), kLabelOther);
    const std::vector<int> cropped = cropToWorkArea(points, o);
    s.cropped_points = static_cast<int>(cropped.size());
    if (cropped.empty()) throw InputError(where + ": no valid depth reading inside the work area");
    std::vector<Eigen::Vector3f> crop_points;
    crop_points.reserve(cropped.size());
    for (int i : cropped) crop_points.push_back(points[i]);
    const std::optional<PlaneFit> fit = fitPlane(crop_points, o.plane);
    if (!fit || fit->inliers < 3)
        throw InputError(where + ": no table plane found among the " + std::to_string(cropped.size()) +
                         " points inside the work area");
    s.plane = fit->plane.orientedTowards(o.viewpoint);

    const std::vector<int> candidates = labelTable(points, cropped, o, s);
    const std::vector<std::vector<int>> clusters = clusterByCells(points, candidates, o.cluster_cell_m);
    ObjectCandidates found = objectCandidates(points, clusters, s.plane, o);
    const std::vector<std::vector<int>> joined = joinFloatingParts(found, o);
    addObjectsBySize(found, joined, s);
    return s;
}

}  // namespace grasp::perception
