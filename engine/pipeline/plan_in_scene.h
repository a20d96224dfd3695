// From a mapped grasp to a plan in a scene (paper IV.B, "objects moved and turned"): what a scene
// recording shows (its table top, the object's pose from its marker), the grasp carried to that
// pose, and HIRO's plan for it.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "grasp/mapping.h"
#include "perception/object_pose.h"
#include "perception/observer.h"
#include "robot/plan.h"

namespace grasp::pipeline {

/// What planning needs from a scene recording.
struct SceneObservation {
    std::string recording;
    int reference_frame = 0;                       ///< the hand-free frame the table and marker were taken from
    robot::TablePlane table;                       ///< the table top in W
    /// The marker's object pose, or why none was found.
    Outcome<perception::ObjectPose> object = Outcome<perception::ObjectPose>::none("not looked for");
};

/// Finds the reference frame, the table plane and the object's pose. Throws InputError for an
/// unreadable recording or one with no table (perception's errors name the file and frame).
SceneObservation observeScene(const std::filesystem::path& recording);
/// The same from an observation of the recording already made (its reference frame and table):
/// only the marker is looked for.
SceneObservation observeScene(const rgbd::RecordingReader& recording, const perception::Observation& observation);

/// The object's pose in a demonstration: from the marker in the hand-free frames between the
/// reference frame and the first frame with a hand (at most ObjectPoseOptions' max_frames).
/// No pose, with the reason, when no marker is seen.
Outcome<perception::ObjectPose> objectPoseOfDemonstration(const rgbd::RecordingReader& recording,
                                                          const perception::Observation& observation);

/// Fills observation.json's X_WO and object_pose (null without a pose).
void addObjectPoseToJson(const std::optional<perception::ObjectPose>& pose, nlohmann::json& observation_json);

/// The planner's goal: the grasp where it was demonstrated, or, with a scene, carried to the object's
/// pose there. No goal, with the reason, when the grasp or the scene lacks the object pose that
/// carrying needs, or the scene shows another object.
Outcome<robot::GraspGoal> goalInScene(const grasping::GraspMapping& grasp, const SceneObservation* scene);

/// {recording, reference_frame, table_plane_W, object_pose or null, no_object_reason}.
nlohmann::json sceneToJson(const SceneObservation& scene);

}  // namespace grasp::pipeline
