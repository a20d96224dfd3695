// The pictures of teach's report: each stage of a case drawn over the recording's colour image
// (the observation's track and contact box, the mapped frames and gripper, the arm at the grasp in
// the scene). Drawn with OpenCV, no GL: teach runs where no renderer does.
#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "dispatch/sim.h"
#include "grasp/mapping.h"
#include "pipeline/observe_demonstration.h"
#include "rgbd/recording.h"
#include "robot/hiro_model.h"
#include "robot/plan.h"

namespace grasp::pipeline {

/// A colour image of a recording and the camera it was taken with, to draw W geometry over.
struct CameraImage {
    rgbd::RecordingInfo info;
    cv::Mat color;  ///< CV_8UC3 BGR; drawn on a copy
};

/// The track (approach orange, final grasp magenta) and the contact candidates' box (green) at the
/// frame shown, with the recognised type. Throws InputError when the file cannot be written.
void drawObservationPicture(const CameraImage& shown, int shown_frame, const std::string& demonstration,
                            const DemonstrationObservation& d, const std::filesystem::path& file);

/// The approach line (cyan), the approach and target frames, the candidates' box, the gripper at
/// the target and C1, C2.
void drawMappingPicture(const CameraImage& shown, const std::string& demonstration, const grasping::MappingInput& input,
                        const grasping::GraspMapping& grasp, const std::filesystem::path& file);

/// The gripper's path and the arm at the grasp in the scene, with the checks' and the sim's verdict
/// (`sim` is read only where the plan is safe).
void drawPlanPicture(const CameraImage& scene, const std::string& caption, const robot::HiroModel& model,
                     const robot::Plan& plan, const dispatch::SimResult& sim, const std::filesystem::path& file);

}  // namespace grasp::pipeline
