// The virtual Kinect's scene is chosen so HIRO can reach every demonstrated grasp: each of the demo
// project's eleven paper cases, mapped from its truth, is within reach of at least one arm. Grasps
// from above are demonstrated further out than HIRO reaches (synth::demonstrationArea: the hand
// must stay beyond the Kinect's minimum range), so those are checked where teach reproduces them,
// carried to the pose of their object's "moved" recording.
#include <filesystem>

#include <gtest/gtest.h>

#include "core/json_fields.h"
#include "grasp/grasp_types.h"
#include "grasp/mapping.h"
#include "project/project.h"
#include "robot/gripper.h"
#include "robot/ik.h"
#include "synth/demonstration.h"

namespace fs = std::filesystem;
using namespace grasp;

TEST(DemoReach, EveryPaperCaseIsReachableByAnArm) {
    const project::Project demo = project::Project::load(fs::path(GRASP_SOURCE_DIR) / "projects" / "demo");
    const char* cases[] = {"box_7",  "box_8",    "box_9",    "dish_2",   "dish_3", "dish_5",
                           "dish_6", "bottle_1", "bottle_4", "kettle_7", "mug_4"};
    for (const char* c : cases)
        if (!fs::exists(demo.find(c)->path / "truth.json"))
            GTEST_SKIP() << demo.find(c)->path << " is not rendered; run ./setup.sh demo first";
    const robot::HiroModel model = robot::HiroModel::load();
    for (const char* c : cases) {
        const std::string file = (demo.find(c)->path / "truth.json").string();
        const nlohmann::json truth = readJsonFile(file);
        const auto mapped = grasping::mapGrasp(grasping::mappingInputFromTruth(truth, file));
        ASSERT_TRUE(mapped) << c << ": " << mapped.reason();
        std::string where = "its demonstration pose";
        Eigen::Isometry3d carry = Eigen::Isometry3d::Identity();
        if (grasping::approachGroup(truth["human_type"].get<int>()) == grasping::ApproachGroup::Z) {
            const project::RecordingEntry* moved = demo.find(truth["object"].get<std::string>() + "_moved");
            ASSERT_NE(moved, nullptr) << c << ": the demo project has no moved recording of its object";
            const synth::DemoOptions there = synth::demoOptionsFromJson(moved->generator, "project.json", moved->name);
            carry = synth::objectPoseW(there.object_pose, there.scene) * JsonReader(truth, file).pose("X_WO").inverse();
            where = moved->name;
        }
        const Eigen::Isometry3d X_WL = carry * mapped->X_WT * robot::X_LG().inverse();
        const auto left = robot::solveIk(model, robot::Arm::Left, X_WL);
        const auto right = robot::solveIk(model, robot::Arm::Right, X_WL);
        EXPECT_TRUE(left.ok || right.ok) << c << " at " << where << ": left: " << left.reason
                                         << "; right: " << right.reason;
    }
}
