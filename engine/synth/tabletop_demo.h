// A small tabletop recording rendered with our renderer: the table, a box, and a skin-coloured
// block that slides towards it. It exists so the studio and its screenshot tests have a recording
// with exact geometry before the virtual Kinect (articulated hand, noise, truth) replaces it.
#pragma once

#include <filesystem>

#include <Eigen/Geometry>

#include "rgbd/recording.h"

namespace grasp::synth {

struct TabletopDemoOptions {
    int frames = 24;      ///< number of frames
    double fps = 30.0;    ///< frames per second written to recording.json
    int enter_frame = 6;  ///< first frame in which the block moves (frames before it: table and box only)
};

/// The scene's facts, in W (metres).
struct TabletopScene {
    double table_top_z = -0.10;                       ///< height of the table top
    Eigen::Vector3d table_size{0.9, 1.2, 0.04};       ///< x, y, z extent of the table slab
    Eigen::Vector3d table_center_xy{0.50, 0.0, 0.0};  ///< x, y of its centre (z unused)
    Eigen::Vector3d box_size{0.20, 0.12, 0.08};       ///< the object
    Eigen::Vector3d box_center_xy{0.45, 0.0, 0.0};
};

/// The Kinect on HIRO's head (HEAD_JOINT0 is 0.5695 m above CHEST_JOINT0), pitched to look at the
/// table in front of the robot.
Eigen::Isometry3d headCameraPose();

/// Renders the demo into the recording folder `out` (written atomically). Needs a current GL context.
/// Throws InputError when `out` cannot be written.
void renderTabletopDemo(const std::filesystem::path& out, const TabletopDemoOptions& options = {},
                        const rgbd::ProgressFn& progress = {});

}  // namespace grasp::synth
