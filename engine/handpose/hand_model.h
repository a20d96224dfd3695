// An articulated human hand with forearm: palm, four fingers of three phalanges, a thumb of
// metacarpal, proximal and distal phalanx, built from tapered capsules (a smooth "sphere-mesh" surface,
// not a few boxes), with the proportions and joint limits of virtual-kinect.md.
//
// Hand frame H: origin at the wrist centre, x towards the fingers, y towards the thumb for a right
// hand (towards the little finger for a left one, which is the right hand mirrored), z out of the
// back of the hand. The palm faces -z.
#pragma once

#include <array>
#include <vector>

#include <Eigen/Geometry>

#include "geometry/triangle_mesh.h"
#include "geometry/primitives.h"

namespace grasp::handpose {

/// Who the hand belongs to.
struct HandShape {
    double scale = 1.0;  ///< 1 = hand length 18.5 cm (wrist crease to middle fingertip)
    bool left = false;
    Eigen::Vector3f skin{0.85f, 0.64f, 0.52f};    ///< linear RGB
    Eigen::Vector3f sleeve{0.13f, 0.16f, 0.30f};  ///< the shirt sleeve over the forearm
};

/// Joint angles in radians. Flexion bends towards the palm; positive spread turns a finger towards
/// the thumb.
struct FingerAngles {
    double spread = 0.0;  ///< MCP abduction, limit +-0.35
    double mcp = 0.0;     ///< 0 .. pi/2
    double pip = 0.0;     ///< 0 .. 1.92 (110 deg)
    double dip = 0.0;     ///< 0 .. 1.40 (80 deg)
};

struct ThumbAngles {
    double cmc_abduction = 0.3;  ///< away from the palm plane, 0 .. 1.0
    double cmc_flexion = 0.2;    ///< across the palm, -0.2 .. 1.0
    double mcp = 0.1;            ///< 0 .. 1.0
    double ip = 0.1;             ///< 0 .. 1.4
};

struct HandPose {
    Eigen::Isometry3d X_WH = Eigen::Isometry3d::Identity();
    std::array<FingerAngles, 4> fingers;  ///< index, middle, ring, little
    ThumbAngles thumb;
    Eigen::Vector3d forearm_dir_W = -Eigen::Vector3d::UnitX();  ///< from the wrist towards the elbow

    /// Clamps every joint to its limits.
    void clampToLimits();
};

enum class HandPart { Palm, Finger, Thumb, WristSkin, Sleeve };

struct HandCapsule {
    HandPart part;
    int chain;  ///< finger 0..3, thumb 4, -1 for the palm and forearm
    Eigen::Vector3d a, b;
    double ra, rb;
};

/// A posed hand in W: its capsules, surfaces and collision spheres.
class PosedHand {
public:
    PosedHand(const HandShape& shape, const HandPose& pose);
    const std::vector<HandCapsule>& capsules() const { return capsules_; }
    /// The skin surface (hand and bare wrist) or the sleeve, in W.
    geometry::TriangleMesh skinMesh(double detail = 1.0) const;
    geometry::TriangleMesh sleeveMesh(double detail = 1.0) const;
    /// Spheres covering the hand (not the sleeve) for chain `chain` (0..4), or all of them (-2).
    std::vector<geometry::CollisionSphere> spheres(int chain = -2, double spacing = 0.004) const;
    /// The point the grasp closes around, in W: in front of the palm's centre.
    Eigen::Vector3d graspCenterW() const { return grasp_center_W_; }

private:
    geometry::TriangleMesh meshOf(bool sleeve, double detail) const;
    std::vector<HandCapsule> capsules_;
    Eigen::Vector3d grasp_center_W_;
};

/// The grasp centre in H for a hand of this shape (in front of the palm's centre).
Eigen::Vector3d graspCenterH(const HandShape& shape);

}  // namespace grasp::handpose
