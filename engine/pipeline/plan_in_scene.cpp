#include "pipeline/plan_in_scene.h"

#include <algorithm>

#include "core/json_fields.h"
#include "dispatch/sim.h"
#include "perception/scene_model.h"
#include "rgbd/recording.h"

namespace grasp::pipeline {

namespace {

SceneObservation sceneAt(const rgbd::RecordingReader& recording, int reference_frame, const perception::Plane& table) {
    SceneObservation scene;
    scene.recording = recording.path().string();
    scene.reference_frame = reference_frame;
    scene.table.normal_W = table.normal;
    scene.table.offset_m = table.offset;
    perception::ObjectPoseOptions pose_options;
    pose_options.first_frame = reference_frame;
    scene.object = perception::findObjectPose(recording, pose_options);
    return scene;
}

}  // namespace

SceneObservation observeScene(const std::filesystem::path& recording) {
    const rgbd::RecordingReader reader(recording);
    const perception::SceneModelOptions options;
    const int reference = perception::chooseReferenceFrame(reader, options);
    return sceneAt(reader, reference, perception::buildSceneModel(reader, reference, options).table_W);
}

SceneObservation observeScene(const rgbd::RecordingReader& recording, const perception::Observation& observation) {
    return sceneAt(recording, observation.reference_frame, observation.table_W);
}

Outcome<perception::ObjectPose> objectPoseOfDemonstration(const rgbd::RecordingReader& recording,
                                                          const perception::Observation& o) {
    perception::ObjectPoseOptions options;
    options.first_frame = std::max(0, o.reference_frame);
    const int hand_free_end = o.track.empty() ? options.first_frame + options.max_frames : o.track.front().frame;
    options.max_frames = std::clamp(hand_free_end - options.first_frame, 1, options.max_frames);
    return perception::findObjectPose(recording, options);
}

void addObjectPoseToJson(const std::optional<perception::ObjectPose>& pose, nlohmann::json& j) {
    j["X_WO"] = pose ? poseToJson(pose->X_WO) : nlohmann::json();
    j["object_pose"] = pose ? perception::objectPoseToJson(*pose) : nlohmann::json();
}

Outcome<robot::GraspGoal> goalInScene(const grasping::GraspMapping& grasp, const SceneObservation* scene) {
    using None = Outcome<robot::GraspGoal>;
    grasping::GraspMapping g = grasp;
    robot::GraspGoal goal;
    if (grasp.table_plane_W) {
        goal.table.normal_W = grasp.table_plane_W->head<3>();
        goal.table.offset_m = grasp.table_plane_W->w();
    }
    if (scene) {
        if (!grasp.X_WO)
            return None::none(
                "the grasp has no object pose (no marker was seen in the demonstration): it cannot be carried to " +
                scene->recording);
        if (!scene->object) return None::none(scene->object.reason());
        if (!grasp.object.empty() && scene->object->object != grasp.object)
            return None::none(scene->recording + " shows the " + scene->object->object +
                              ", the grasp was taught on the " + grasp.object);
        g = grasping::carryGrasp(grasp, scene->object->X_WO);
        g.object = scene->object->object;
        goal.table = scene->table;
    }
    goal.X_WA = g.X_WA;
    goal.X_WT = g.X_WT;
    goal.width_m = g.width_m;
    goal.c1_W = g.c1_W;
    goal.c2_W = g.c2_W;
    goal.object = g.object;
    goal.X_WO = g.X_WO;
    if (!goal.object.empty() && goal.X_WO)
        for (const Eigen::Vector3d& p_O : dispatch::objectSurfaceSamples(goal.object, 0.003))
            goal.object_points_W.push_back(*goal.X_WO * p_O);
    return goal;
}

nlohmann::json sceneToJson(const SceneObservation& scene) {
    return {{"recording", scene.recording},
            {"reference_frame", scene.reference_frame},
            {"table_plane_W",
             {{"normal", {scene.table.normal_W.x(), scene.table.normal_W.y(), scene.table.normal_W.z()}},
              {"offset", scene.table.offset_m}}},
            {"object_pose", scene.object ? perception::objectPoseToJson(*scene.object) : nlohmann::json()},
            {"no_object_reason", scene.object.reason()}};
}

}  // namespace grasp::pipeline
