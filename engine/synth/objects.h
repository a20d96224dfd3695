// The paper's five objects (box, dish, plastic bottle, mug, kettle) at real-world sizes, built from
// analytic solids so that their surfaces have exact distances. Each has its frame O (origin on the
// table at the object's footprint, z up, x towards the far side when the object is unturned), an
// ArUco marker of known size and pose in O, and the grasp regions of the human types the paper
// demonstrated on it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "geometry/triangle_mesh.h"
#include "geometry/primitives.h"

namespace grasp::synth {

/// An ArUco marker (OpenCV's DICT_4X4_50). Its frame M follows OpenCV: origin at the centre, x to
/// the right and y up in the marker image, z out of the printed face.
struct MarkerSpec {
    int id = 0;
    double size_m = 0.06;  ///< side of the black square
    Eigen::Isometry3d X_OM = Eigen::Isometry3d::Identity();
};

/// Where a human type grasps the object: the point the hand's grasp centre goes to, in O.
struct GraspRegion {
    int human_type = 0;
    Eigen::Vector3d center_O = Eigen::Vector3d::Zero();
};

struct ObjectPart {
    std::shared_ptr<geometry::Primitive> solid;
    Eigen::Vector3f color;  ///< linear RGB, 0..1
    bool support = false;   ///< the marker board under the object: part of the rigid body, not of the item
};

struct ObjectModel {
    std::string name;
    std::vector<ObjectPart> parts;
    MarkerSpec marker;
    std::vector<GraspRegion> regions;

    /// Exact signed distance to the object's surface from p_O (metres, < 0 inside); with
    /// `with_support` false, to the item alone (without its marker board).
    double signedDistance(const Eigen::Vector3d& p_O, bool with_support = true) const;
    /// The coloured surface in O (without the marker); with `with_support` false, the item alone.
    geometry::TriangleMesh mesh(double detail = 1.0, bool with_support = true) const;
    /// The grasp region of `human_type`, or nullptr when the paper did not demonstrate it here.
    const GraspRegion* region(int human_type) const;
};

/// "box", "dish", "bottle", "mug", "kettle".
const std::vector<std::string>& objectNames();
/// Throws InputError naming the known objects for an unknown name.
ObjectModel makeObject(const std::string& name);

/// The marker's printed square with a one-cell white quiet zone, as a textured quad in O, and its
/// texture (8-bit BGR, `pixels_per_cell` per marker cell).
geometry::TriangleMesh markerQuad(const MarkerSpec& marker);
cv::Mat markerTexture(const MarkerSpec& marker, int pixels_per_cell = 32);

/// The paper's cases: (object, human type) for box 7, 8, 9; dish 2, 3, 5, 6; bottle 1, 4; kettle 7; mug 4.
std::vector<std::pair<std::string, int>> paperCases();

}  // namespace grasp::synth
