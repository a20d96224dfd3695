// Analytic solids the synthetic objects and the hand are built from. Each gives its exact signed
// distance (metres; negative inside), used to close the fingers on an object without
// interpenetration, and a triangle mesh of its surface for rendering.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "geometry/triangle_mesh.h"

namespace grasp::geometry {

class Primitive {
public:
    virtual ~Primitive() = default;
    /// Signed distance from p (in the primitive's parent frame) to the surface; < 0 inside.
    virtual double signedDistance(const Eigen::Vector3d& p) const = 0;
    /// The surface in the parent frame; `detail` scales the tessellation (1 = default).
    virtual TriangleMesh mesh(double detail = 1.0) const = 0;
};

/// An axis-aligned box of edge lengths `size` centred at `center`.
class BoxSolid : public Primitive {
public:
    BoxSolid(Eigen::Vector3d center, Eigen::Vector3d size) : center_(std::move(center)), size_(std::move(size)) {}
    double signedDistance(const Eigen::Vector3d& p) const override;
    TriangleMesh mesh(double detail) const override;

private:
    Eigen::Vector3d center_, size_;
};

/// A solid of revolution about z: the closed profile polygon (radius >= 0, z) is revolved. Its
/// distance is exact: a point's nearest surface point lies in its own meridian half-plane.
class LatheSolid : public Primitive {
public:
    /// `profile` runs counter-clockwise in the (r, z) half-plane and is closed implicitly; points
    /// with r = 0 lie on the axis. `origin` shifts the solid.
    LatheSolid(std::vector<Eigen::Vector2d> profile, Eigen::Vector3d origin = Eigen::Vector3d::Zero());
    double signedDistance(const Eigen::Vector3d& p) const override;
    TriangleMesh mesh(double detail) const override;

private:
    std::vector<Eigen::Vector2d> profile_;
    Eigen::Vector3d origin_;
};

/// Part of a torus (a handle): tube radius `tube`, centre-line radius `ring`, in the plane spanned by
/// the frame's x and y axes, between angles `from` and `to` (rad, about the frame's z), capped by spheres.
class TorusArcSolid : public Primitive {
public:
    TorusArcSolid(Eigen::Isometry3d X_PT, double ring, double tube, double from, double to)
        : X_PT_(std::move(X_PT)), ring_(ring), tube_(tube), from_(from), to_(to) {}
    double signedDistance(const Eigen::Vector3d& p) const override;
    TriangleMesh mesh(double detail) const override;

private:
    Eigen::Isometry3d X_PT_;
    double ring_, tube_, from_, to_;
};

/// A point's distance to the capsule from `a` (radius `ra`) to `b` (radius `rb`): its distance to the
/// axis less the radius there (exact for equal radii), negative inside. With `normal`, also the unit
/// direction from the axis towards the point.
double capsuleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double ra,
                       double rb, Eigen::Vector3d* normal = nullptr);

/// A capsule with radii varying linearly from `ra` at `a` to `rb` at `b` (a cone between spheres).
class CapsuleSolid : public Primitive {
public:
    CapsuleSolid(Eigen::Vector3d a, Eigen::Vector3d b, double ra, double rb)
        : a_(std::move(a)), b_(std::move(b)), ra_(ra), rb_(rb) {}
    /// Distance to the union of spheres swept along the segment (exact for equal radii).
    double signedDistance(const Eigen::Vector3d& p) const override;
    TriangleMesh mesh(double detail) const override;

private:
    Eigen::Vector3d a_, b_;
    double ra_, rb_;
};

/// A sphere sampled on a solid, for collision tests: a point and a radius (metres).
struct CollisionSphere {
    Eigen::Vector3d center;
    double radius;
};

/// Spheres covering the capsule from a to b, spaced at most `spacing` apart.
std::vector<CollisionSphere> capsuleSpheres(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double ra, double rb,
                                            double spacing);

}  // namespace grasp::geometry
