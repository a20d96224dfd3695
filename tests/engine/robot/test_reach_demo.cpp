// The virtual Kinect's scene is chosen so HIRO can reach every demonstrated grasp: the demo
// project's eleven paper cases, mapped from their truth, are within reach of at least one arm.
#include <filesystem>

#include <gtest/gtest.h>

#include "core/json_fields.h"
#include "grasp/mapping.h"
#include "robot/gripper.h"
#include "robot/ik.h"

namespace fs = std::filesystem;
using namespace grasp;

TEST(DemoReach, EveryPaperCaseIsReachableByAnArm) {
    const fs::path dir = fs::path(GRASP_SOURCE_DIR) / "projects" / "demo" / "recordings";
    const char* cases[] = {"box_7", "box_8", "box_9", "dish_2", "dish_3", "dish_5",
                           "dish_6", "bottle_1", "bottle_4", "kettle_7", "mug_4"};
    for (const char* c : cases)
        if (!fs::exists(dir / c / "truth.json"))
            GTEST_SKIP() << dir / c << " is not rendered; run ./setup.sh demo first";
    const robot::HiroModel model = robot::HiroModel::load();
    for (const char* c : cases) {
        const std::string file = (dir / c / "truth.json").string();
        const auto mapped = grasping::mapGrasp(grasping::mappingInputFromTruth(readJsonFile(file), file));
        ASSERT_TRUE(mapped.grasp) << c << ": " << mapped.reason;
        const Eigen::Isometry3d X_WL = mapped.grasp->X_WT * robot::X_LG().inverse();
        const auto left = robot::solveIk(model, robot::Arm::Left, X_WL);
        const auto right = robot::solveIk(model, robot::Arm::Right, X_WL);
        EXPECT_TRUE(left.ok || right.ok) << c << ": left: " << left.reason << "; right: " << right.reason;
    }
}
