#include "perception/segmentation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "core/errors.h"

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

// Table inliers; object candidates above the plane. Labels the inliers in `s` and returns the
// candidates.
std::vector<int> labelTable(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& cropped,
                            const SegmentOptions& o, SceneSegmentation& s) {
    const float band = static_cast<float>(o.plane.inlier_distance_m);
    const Eigen::Vector3f n = s.plane.normal.cast<float>();
    const float d = static_cast<float>(s.plane.offset);
    std::vector<int> candidates;
    for (int i : cropped) {
        const float h = n.dot(points[i]) + d;
        if (std::abs(h) < band) {
            s.labels[i] = kLabelTable;
            ++s.plane_inliers;
        } else if (h >= o.object_min_height_m) {
            candidates.push_back(i);
        }
    }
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
