// One cloud to a support plane and the objects standing on it: crop, RANSAC plane with refinement,
// the table's points (an inlier band that follows the sensor's noise, grown over an organised cloud),
// clusters above the plane. `observe` (on a recording's reference frame, in W) and `segment` (on
// one PCD cloud, in C) run this same code.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "perception/plane.h"

namespace grasp::perception {

/// Per-point labels of a segmentation.
inline constexpr int kLabelOther = 0;  ///< invalid, outside the crop, below the plane, not an object
inline constexpr int kLabelTable = 1;  ///< within the plane's inlier band
/// Object k (1-based, largest first) is labelled kLabelTable + k.
inline int objectLabel(int object_id) { return kLabelTable + object_id; }

struct SegmentOptions {
    PlaneFitOptions plane;
    /// Only points inside this box (frame of the points, metres) take part; unset: all finite points.
    std::optional<Eigen::Vector3d> crop_min, crop_max;
    /// A point on the sensor's side of the plane (e.g. the camera centre): the plane's normal is turned
    /// towards it, so heights above the table are positive.
    Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
    double object_min_height_m = 0.012;  ///< points at least this high above the plane may be objects
    double object_max_height_m = 0.45;   ///< a cluster reaching higher is no object on the table (a wall)
    /// An object's lowest point is at most this high (it stands on the table). Generous because the
    /// Kinect loses the grazing lower part of faces seen from above (a box seen from HIRO's head).
    double support_gap_m = 0.07;
    /// A cluster that does not reach down to the table joins an object whose box is at most this
    /// far from its own (a part whose ends the sensor lost: the kettle's handle; its spout's tip,
    /// 7 cm beyond the body's seen box, the spout's root hidden behind the body); else it is dropped.
    double attach_gap_m = 0.07;
    /// The table's band follows the sensor's axial noise at each point's range from the viewpoint
    /// (this many sigma plus one depth step, perception/kinect_noise.h), never narrower than
    /// plane.inlier_distance_m: far from the sensor a 1 cm band misses the table's noisy points.
    /// 0: the fixed band only.
    double table_band_k_sigma = 3.0;
    /// The points' image width when they are an organised cloud (row by row); 0: unorganised. Then
    /// the table is the regions grown over neighbouring pixels from the plane's inliers, through
    /// points inside the band whose surface turns less than `table_normal_deg` from the plane's (an
    /// object's foot inside the band is a wall, not table), and its enclosed holes of at most
    /// `table_hole_px` pixels whose points lie below object_min_height_m are closed.
    int image_width = 0;
    double table_normal_deg = 35.0;
    int table_hole_px = 60;
    /// ... and of the regions so grown, those at least this share of the largest (a flat patch cut
    /// off by steep walls, a dish's floor inside the band, is not table).
    double table_min_region_share = 0.1;
    double cluster_cell_m = 0.01;  ///< clusters connect through occupied cells of this size
    int min_object_points = 150;   ///< smaller clusters are noise
};

struct ObjectCluster {
    int id = 0;  ///< 1-based, largest first
    int points = 0;
    Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero(), centroid = Eigen::Vector3d::Zero();
    double height_m = 0.0;  ///< its highest point above the plane
};

struct SceneSegmentation {
    Plane plane;              ///< oriented towards the viewpoint
    int plane_inliers = 0;    ///< inside the crop
    int cropped_points = 0;   ///< finite points inside the crop
    std::vector<int> labels;  ///< one per input point, same order (kLabelOther, kLabelTable, objectLabel(k))
    std::vector<ObjectCluster> objects;
};

/// Segments `points` (NaN = no reading). Throws InputError, its message starting with `where`, when
/// no finite point lies inside the crop or no plane is found there.
SceneSegmentation segmentScene(const std::vector<Eigen::Vector3f>& points, const SegmentOptions& options,
                               const std::string& where);

}  // namespace grasp::perception
