#include "perception/plane.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>

namespace grasp::perception {

Plane Plane::orientedTowards(const Eigen::Vector3d& towards) const {
    if (distance(towards) >= 0) return *this;
    return {-normal, -offset};
}

Plane planeThrough(const std::vector<Eigen::Vector3f>& points) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : points) mean += p.cast<double>();
    mean /= static_cast<double>(points.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : points) {
        const Eigen::Vector3d q = p.cast<double>() - mean;
        cov += q * q.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    const Eigen::Vector3d n = eig.eigenvectors().col(0).normalized();
    return {n, -n.dot(mean)};
}

double planeAngleDeg(const Plane& a, const Plane& b) {
    const double c = std::min(1.0, std::abs(a.normal.dot(b.normal)));
    return std::acos(c) * 180.0 / M_PI;
}

std::optional<PlaneFit> fitPlane(const std::vector<Eigen::Vector3f>& points, const PlaneFitOptions& o) {
    if (points.size() < 3) return std::nullopt;
    std::mt19937_64 rng(o.seed);
    // Score on an evenly strided sample: deterministic and cheap.
    std::vector<Eigen::Vector3f> sample;
    const size_t stride = std::max<size_t>(1, points.size() / static_cast<size_t>(std::max(3, o.max_sample_points)));
    for (size_t i = 0; i < points.size(); i += stride) sample.push_back(points[i]);
    std::uniform_int_distribution<size_t> pick(0, sample.size() - 1);
    const double cos_max = std::cos(o.max_axis_angle_deg * M_PI / 180.0);
    const float band = static_cast<float>(o.inlier_distance_m);

    int best_count = 0;
    Plane best;
    for (int it = 0; it < o.iterations; ++it) {
        const Eigen::Vector3d a = sample[pick(rng)].cast<double>(), b = sample[pick(rng)].cast<double>(),
                              c = sample[pick(rng)].cast<double>();
        Eigen::Vector3d n = (b - a).cross(c - a);
        const double len = n.norm();
        if (len < 1e-9) continue;
        n /= len;
        if (o.axis && std::abs(n.dot(o.axis->normalized())) < cos_max) continue;
        const Eigen::Vector3f nf = n.cast<float>();
        const float df = static_cast<float>(-n.dot(a));
        int count = 0;
        for (const auto& p : sample) count += std::abs(nf.dot(p) + df) < band;
        if (count > best_count) {
            best_count = count;
            best = {n, -n.dot(a)};
        }
    }
    if (best_count == 0) return std::nullopt;

    // Refine: least squares on the inliers of all points, a few times.
    PlaneFit fit{best, 0};
    std::vector<Eigen::Vector3f> inliers;
    for (int r = 0; r <= o.refine_iterations; ++r) {
        inliers.clear();
        const Eigen::Vector3f nf = fit.plane.normal.cast<float>();
        const float df = static_cast<float>(fit.plane.offset);
        for (const auto& p : points)
            if (std::abs(nf.dot(p) + df) < band) inliers.push_back(p);
        fit.inliers = static_cast<int>(inliers.size());
        if (r == o.refine_iterations || inliers.size() < 3) break;
        const Plane refined = planeThrough(inliers);
        fit.plane = refined.normal.dot(fit.plane.normal) < 0 ? Plane{-refined.normal, -refined.offset} : refined;
    }
    return fit;
}

}  // namespace grasp::perception
