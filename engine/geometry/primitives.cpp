#include "geometry/primitives.h"

#include <algorithm>
#include <cmath>

namespace grasp::geometry {
namespace {


// Distance from q to segment ab in 2D.
double segmentDistance2(const Eigen::Vector2d& q, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((q - a).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
    return (q - (a + t * ab)).norm();
}

// A sphere of radius r at c, as a UV sphere.
TriangleMesh sphereMesh(const Eigen::Vector3d& c, double r, int rings, int segments) {
    TriangleMesh m;
    for (int i = 0; i <= rings; ++i) {
        const double phi = M_PI * i / rings;
        for (int j = 0; j <= segments; ++j) {
            const double theta = 2.0 * M_PI * j / segments;
            const Eigen::Vector3d n(std::sin(phi) * std::cos(theta), std::sin(phi) * std::sin(theta), std::cos(phi));
            m.vertices.push_back((c + r * n).cast<float>());
            m.normals.push_back(n.cast<float>());
        }
    }
    const auto stride = static_cast<std::uint32_t>(segments + 1);
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            const std::uint32_t a = i * stride + j, b = a + stride;
            m.triangles.push_back({a, b, a + 1});
            m.triangles.push_back({a + 1, b, b + 1});
        }
    return m;
}

// An open tube between circles (ca, ra) and (cb, rb) around the axis ab.
TriangleMesh frustumMesh(const Eigen::Vector3d& ca, const Eigen::Vector3d& cb, double ra, double rb, int segments) {
    TriangleMesh m;
    const Eigen::Vector3d axis = (cb - ca).normalized();
    const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
    const double len = (cb - ca).norm();
    // The side's normal tilts by the cone's slope.
    const double slope = (ra - rb) / std::max(len, 1e-9);
    for (int j = 0; j <= segments; ++j) {
        const double t = 2.0 * M_PI * j / segments;
        const Eigen::Vector3d radial = std::cos(t) * u + std::sin(t) * v;
        const Eigen::Vector3d n = (radial + slope * axis).normalized();
        m.vertices.push_back((ca + ra * radial).cast<float>());
        m.normals.push_back(n.cast<float>());
        m.vertices.push_back((cb + rb * radial).cast<float>());
        m.normals.push_back(n.cast<float>());
    }
    for (int j = 0; j < segments; ++j) {
        const std::uint32_t a = 2 * j;
        m.triangles.push_back({a, a + 2, a + 1});
        m.triangles.push_back({a + 1, a + 2, a + 3});
    }
    return m;
}

int scaled(int n, double detail) { return std::max(4, static_cast<int>(std::lround(n * detail))); }

}  // namespace

double BoxSolid::signedDistance(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = (p - center_).cwiseAbs() - 0.5 * size_;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

TriangleMesh BoxSolid::mesh(double) const {
    TriangleMesh m = geometry::makeBox(size_.cast<float>());
    for (auto& v : m.vertices) v += center_.cast<float>();
    return m;
}

LatheSolid::LatheSolid(std::vector<Eigen::Vector2d> profile, Eigen::Vector3d origin)
    : profile_(std::move(profile)), origin_(std::move(origin)) {}

double LatheSolid::signedDistance(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - origin_;
    const Eigen::Vector2d q(std::hypot(d.x(), d.y()), d.z());
    double best = 1e18;
    bool inside = false;
    const size_t n = profile_.size();
    for (size_t i = 0, j = n - 1; i < n; j = i++) {
        const Eigen::Vector2d& a = profile_[j];
        const Eigen::Vector2d& b = profile_[i];
        best = std::min(best, segmentDistance2(q, a, b));
        // Even-odd rule for the inside test in the (r, z) half-plane.
        if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x())
            inside = !inside;
    }
    return inside ? -best : best;
}

TriangleMesh LatheSolid::mesh(double detail) const {
    TriangleMesh m;
    const int segments = scaled(48, detail);
    const size_t n = profile_.size();
    // Each profile edge becomes a band; edges on the axis (r = 0 at both ends) are skipped.
    for (size_t i = 0; i < n; ++i) {
        const Eigen::Vector2d a = profile_[i], b = profile_[(i + 1) % n];
        if (a.x() < 1e-12 && b.x() < 1e-12) continue;
        const Eigen::Vector2d edge = b - a;
        // Outward normal of a counter-clockwise profile: the edge turned clockwise.
        const Eigen::Vector2d n2 = Eigen::Vector2d(edge.y(), -edge.x()).normalized();
        const auto base = static_cast<std::uint32_t>(m.vertices.size());
        for (int j = 0; j <= segments; ++j) {
            const double t = 2.0 * M_PI * j / segments;
            const double c = std::cos(t), s = std::sin(t);
            const Eigen::Vector3f normal(float(n2.x() * c), float(n2.x() * s), float(n2.y()));
            m.vertices.emplace_back(float(origin_.x() + a.x() * c), float(origin_.y() + a.x() * s),
                                    float(origin_.z() + a.y()));
            m.normals.push_back(normal);
            m.vertices.emplace_back(float(origin_.x() + b.x() * c), float(origin_.y() + b.x() * s),
                                    float(origin_.z() + b.y()));
            m.normals.push_back(normal);
        }
        for (int j = 0; j < segments; ++j) {
            const std::uint32_t k = base + 2 * j;
            m.triangles.push_back({k, k + 2, k + 1});
            m.triangles.push_back({k + 1, k + 2, k + 3});
        }
    }
    return m;
}

double TorusArcSolid::signedDistance(const Eigen::Vector3d& p_P) const {
    const Eigen::Vector3d p = X_PT_.inverse() * p_P;
    double angle = std::atan2(p.y(), p.x());
    // Clamp the angle into [from, to] (handling wrap-around) to find the nearest centre-line point.
    const double mid = 0.5 * (from_ + to_), half = 0.5 * (to_ - from_);
    double rel = std::remainder(angle - mid, 2.0 * M_PI);
    rel = std::clamp(rel, -half, half);
    angle = mid + rel;
    const Eigen::Vector3d centre(ring_ * std::cos(angle), ring_ * std::sin(angle), 0.0);
    return (p - centre).norm() - tube_;
}

TriangleMesh TorusArcSolid::mesh(double detail) const {
    TriangleMesh m;
    const int along = scaled(32, detail), around = scaled(16, detail);
    for (int i = 0; i <= along; ++i) {
        const double a = from_ + (to_ - from_) * i / along;
        const Eigen::Vector3d c(ring_ * std::cos(a), ring_ * std::sin(a), 0.0);
        const Eigen::Vector3d radial(std::cos(a), std::sin(a), 0.0);
        for (int j = 0; j <= around; ++j) {
            const double b = 2.0 * M_PI * j / around;
            const Eigen::Vector3d n = std::cos(b) * radial + std::sin(b) * Eigen::Vector3d::UnitZ();
            m.vertices.push_back((X_PT_ * (c + tube_ * n)).cast<float>());
            m.normals.push_back((X_PT_.linear() * n).cast<float>());
        }
    }
    const auto stride = static_cast<std::uint32_t>(around + 1);
    for (int i = 0; i < along; ++i)
        for (int j = 0; j < around; ++j) {
            const std::uint32_t a = i * stride + j, b = a + stride;
            m.triangles.push_back({a, a + 1, b});
            m.triangles.push_back({a + 1, b + 1, b});
        }
    // Round caps at both ends.
    for (double a : {from_, to_}) {
        const Eigen::Vector3d c = X_PT_ * Eigen::Vector3d(ring_ * std::cos(a), ring_ * std::sin(a), 0.0);
        m.append(sphereMesh(c, tube_, scaled(8, detail), around));
    }
    return m;
}

double capsuleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double ra,
                       double rb, Eigen::Vector3d* normal) {
    const Eigen::Vector3d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
    const Eigen::Vector3d d = p - (a + t * ab);
    const double n = d.norm();
    if (normal) *normal = n > 1e-9 ? Eigen::Vector3d(d / n) : Eigen::Vector3d::UnitZ();
    return n - (ra + t * (rb - ra));
}

double CapsuleSolid::signedDistance(const Eigen::Vector3d& p) const { return capsuleDistance(p, a_, b_, ra_, rb_); }

TriangleMesh CapsuleSolid::mesh(double detail) const {
    const int segments = scaled(20, detail);
    TriangleMesh m = frustumMesh(a_, b_, ra_, rb_, segments);
    m.append(sphereMesh(a_, ra_, scaled(10, detail), segments));
    m.append(sphereMesh(b_, rb_, scaled(10, detail), segments));
    return m;
}

std::vector<CollisionSphere> capsuleSpheres(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double ra, double rb,
                                            double spacing) {
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    std::vector<CollisionSphere> out;
    for (int i = 0; i <= n; ++i) {
        const double t = double(i) / n;
        out.push_back({a + t * (b - a), ra + t * (rb - ra)});
    }
    return out;
}

}  // namespace grasp::geometry
