// The planner against analytic facts (FK of the waypoints, the speed limits from the URDF, a target
// out of reach, fingers under the table), and the reproduction pipeline on rendered demonstrations:
// observed, mapped, carried to the object's pose in another recording, planned and simulated,
// against the synthetic truth carried by the true object poses.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "core/image_file.h"
#include "core/json_fields.h"
#include "dispatch/sim.h"
#include "grasp/mapping.h"
#include "perception/observer.h"
#include "pipeline/observe_demonstration.h"
#include "pipeline/plan_in_scene.h"
#include "pipeline/reachability.h"
#include "robot/gripper.h"
#include "robot/plan.h"
#include "support/cli_runner.h"
#include "support/egl_fixture.h"
#include "support/temp_dir.h"
#include "synth/demonstration.h"

namespace fs = std::filesystem;
using namespace grasp;

namespace {

// A top grasp in front of the robot: approach -z_W, closing along y_W (robot type 5).
robot::GraspGoal topGrasp(const Eigen::Vector3d& target_W, double width_m) {
    robot::GraspGoal g;
    g.X_WT.linear() = grasping::gripperRotation(-Eigen::Vector3d::UnitZ(), 5);
    g.X_WT.translation() = target_W;
    g.X_WA = g.X_WT;
    g.X_WA.translation() += Eigen::Vector3d(0, 0, 0.08);
    g.width_m = width_m;
    g.c1_W = target_W - 0.5 * width_m * g.X_WT.linear().col(1);
    g.c2_W = target_W + 0.5 * width_m * g.X_WT.linear().col(1);
    return g;  // table top at z = -0.12 (TablePlane's default)
}

const robot::Waypoint& waypoint(const robot::Plan& plan, const std::string& name) {
    for (const auto& w : plan.waypoints)
        if (w.name == name) return w;
    throw std::runtime_error("no waypoint " + name);
}

}  // namespace

TEST(Plan, ReachesATopGraspAlongItsWaypointsWithinTheSpeedLimits) {
    const robot::HiroModel model = robot::HiroModel::load();
    const robot::GraspGoal goal = topGrasp({0.36, 0.05, -0.05}, 0.05);
    const robot::PlanResult r = robot::planGrasp(model, goal);
    ASSERT_TRUE(r.plan) << r.plan.reason();
    const robot::Plan& plan = *r.plan;
    EXPECT_TRUE(plan.safe()) << plan.refusal();
    ASSERT_EQ(plan.attempts.size(), 2u);
    const auto& [left, right] = std::pair(plan.attempts[0], plan.attempts[1]);
    EXPECT_EQ(plan.arm, left.margin_rad >= right.margin_rad ? robot::Arm::Left : robot::Arm::Right)
        << "auto takes the arm with the larger joint-limit margin";

    // FK of the key waypoints puts the closed pads' centre where the goal says (independent of IK).
    const auto pads = [&](const robot::Waypoint& w) -> Eigen::Vector3d {
        const Eigen::Isometry3d X = model.forward(plan.arm, w.q);
        return 0.5 * (X * robot::padCentreL(plan.close_width_m, 0) + X * robot::padCentreL(plan.close_width_m, 1));
    };
    EXPECT_LT((pads(waypoint(plan, "target")) - goal.X_WT.translation()).norm(), 1e-4)
        << "tilt " << plan.tilt_deg << " raised " << plan.target_raised_m;
    EXPECT_LT((pads(waypoint(plan, "approach")) - goal.X_WA.translation()).norm(), 1e-4);
    EXPECT_LT((pads(waypoint(plan, "pre_approach")) - (goal.X_WA.translation() + Eigen::Vector3d(0, 0, 0.10))).norm(),
              1e-4)
        << "10 cm back along the approach (up, for a top grasp)";
    EXPECT_NEAR(pads(waypoint(plan, "lift")).z() - goal.X_WT.translation().z(), 0.10, 1e-4);
    EXPECT_NEAR(waypoint(plan, "close").gripper_width_m, 0.045, 1e-9) << "W less the 5 mm squeeze";
    EXPECT_NEAR(robot::widthForFingerAngle(plan.hand_angles_rad[0]), plan.close_width_m, 1e-9);

    // Every segment within the joints' speed limits as the URDF gives them.
    const auto& joints = model.armJoints(plan.arm);
    for (size_t i = 1; i < plan.waypoints.size(); ++i) {
        const double dt = plan.waypoints[i].time_from_start_s - plan.waypoints[i - 1].time_from_start_s;
        ASSERT_GT(dt, 0.0);
        for (int k = 0; k < 6; ++k)
            EXPECT_LE(std::abs(plan.waypoints[i].q[k] - plan.waypoints[i - 1].q[k]) / dt, joints[k].velocity_rad_s)
                << plan.waypoints[i].name << " " << joints[k].name;
    }
    // The controllers' interpolation: halfway along a segment is the mean of its ends.
    const auto& a = plan.waypoints[1];
    const auto& b = plan.waypoints[2];
    EXPECT_LT((robot::jointsAt(plan, 0.5 * (a.time_from_start_s + b.time_from_start_s)) - 0.5 * (a.q + b.q)).norm(),
              1e-12);

    // plan.json round trip.
    const robot::Plan back = robot::planFromJson(robot::planToJson(plan), "plan.json");
    ASSERT_EQ(back.waypoints.size(), plan.waypoints.size());
    EXPECT_LT((back.waypoints.back().q - plan.waypoints.back().q).norm(), 1e-12);
    EXPECT_EQ(back.safe(), plan.safe());
    EXPECT_EQ(back.arm, plan.arm);
}

// A thin plate standing on the table under a top grasp, 4 mm thick and off the mapped target's middle
// (C1, C2 8 mm either side of it): the mapped pads would grip air on one side, so the pads close on
// the plate (the target slides to its middle, the width is its thickness). A plate as thick as the
// mapped width, centred, is gripped as mapped.
TEST(Plan, PadsCloseOnTheObjectsSurfaceWhereTheMappedPadsWouldGripAir) {
    const robot::HiroModel model = robot::HiroModel::load();
    auto plate = [](double y0, double y1) {
        std::vector<Eigen::Vector3d> points;  // its two faces, sampled every 2 mm
        for (double x = 0.34; x <= 0.38 + 1e-9; x += 0.002)
            for (double z = -0.12; z <= -0.04 + 1e-9; z += 0.002)
                for (double y : {y0, y1}) points.emplace_back(x, y, z);
        return points;
    };
    robot::GraspGoal goal = topGrasp({0.36, 0.05, -0.05}, 0.016);
    goal.object_points_W = plate(0.049, 0.053);
    const robot::PlanResult r = robot::planGrasp(model, goal);
    ASSERT_TRUE(r.plan) << r.plan.reason();
    const robot::Plan& plan = *r.plan;
    ASSERT_TRUE(plan.safe()) << plan.refusal();
    EXPECT_TRUE(plan.closes_on_surface);
    EXPECT_NEAR(plan.target_slide_m, 0.001, 1e-6) << "to the plate's middle, +1 mm along y";
    EXPECT_NEAR(plan.close_width_m, 0.0, 1e-9) << "its 4 mm less the 5 mm squeeze";
    const Eigen::Isometry3d X = model.forward(plan.arm, waypoint(plan, "close").q);
    const Eigen::Vector3d pads = 0.5 * (X * robot::padCentreL(plan.close_width_m, 0) +
                                        X * robot::padCentreL(plan.close_width_m, 1));
    EXPECT_NEAR(pads.y(), 0.051, 1e-4);
    EXPECT_LT(plan.contact_miss_m, 1e-4) << "the pads end between C1 (y = 0.042) and C2 (y = 0.058), on their line";

    goal.object_points_W = plate(0.0445, 0.0555);  // 11 mm, centred: the mapped pads (16 - 5 mm) grip it
    const robot::PlanResult as_mapped = robot::planGrasp(model, goal);
    ASSERT_TRUE(as_mapped.plan) << as_mapped.plan.reason();
    EXPECT_TRUE(as_mapped.plan->closes_on_surface);
    EXPECT_DOUBLE_EQ(as_mapped.plan->target_slide_m, 0.0);
    EXPECT_NEAR(as_mapped.plan->close_width_m, 0.011, 1e-9) << "W less the 5 mm squeeze";
}

// Table I's box can be wider than the object (it spans the hidden fingers): a 118 mm mapping over
// a 107 mm block is more than the gripper opens, but the block between the pads fits it, so the pads
// close on the block. Without the object's surface the same mapping is refused.
TEST(Plan, AMappingWiderThanTheGripperClosesOnAnObjectThatFits) {
    const robot::HiroModel model = robot::HiroModel::load();
    robot::GraspGoal goal = topGrasp({0.36, 0.0, -0.06}, 0.118);
    for (double x = 0.34; x <= 0.38 + 1e-9; x += 0.002)
        for (double z = -0.12; z <= -0.045 + 1e-9; z += 0.002)
            for (double y : {-0.0535, 0.0535}) goal.object_points_W.emplace_back(x, y, z);
    const robot::PlanResult r = robot::planGrasp(model, goal);
    ASSERT_TRUE(r.plan) << r.plan.reason();
    ASSERT_TRUE(r.plan->safe()) << r.plan->refusal();
    EXPECT_TRUE(r.plan->closes_on_surface);
    EXPECT_NEAR(r.plan->close_width_m, robot::kGripperMaxWidthM - 0.005, 1e-9)
        << "as wide as it opens less the squeeze: the closed pads end 1.9 mm from the block's faces, within the grip tolerance";
    EXPECT_DOUBLE_EQ(r.plan->goal.width_m, 0.118) << "the plan keeps the mapping it was given";
    ASSERT_FALSE(r.plan->notes.empty());
    EXPECT_NE(r.plan->notes.front().find("more than the gripper opens"), std::string::npos) << r.plan->notes.front();
    goal.object_points_W.clear();
    EXPECT_FALSE(robot::planGrasp(model, goal).plan);
}

// A wall where one open finger comes down: no retreat clears it, so the plan fails its
// fingers_clear_object check (the sim's test, along the interpolated trajectory) and is refused;
// 3 cm further out the same grasp passes it.
TEST(Plan, OpenFingersThroughTheObjectAreRefused) {
    const robot::HiroModel model = robot::HiroModel::load();
    auto wall = [](double y) {
        std::vector<Eigen::Vector3d> points;  // 4 mm thick, from the table to 20 cm above it
        for (double x = 0.30; x <= 0.42 + 1e-9; x += 0.003)
            for (double z = -0.12; z <= 0.08 + 1e-9; z += 0.003)
                for (double dy : {0.0, 0.004}) points.emplace_back(x, y + dy, z);
        return points;
    };
    robot::PlanOptions o;
    o.tilt_step_deg = 0.0;                                       // the grasp as given
    robot::GraspGoal goal = topGrasp({0.36, 0.0, -0.05}, 0.05);  // opens to 100 mm: finger axes at y = +-56 mm
    goal.object_points_W = wall(0.054);
    const robot::PlanResult r = robot::planGrasp(model, goal, o);
    ASSERT_TRUE(r.plan) << r.plan.reason();
    EXPECT_FALSE(r.plan->safe());
    EXPECT_NE(r.plan->refusal().find("fingers_clear_object failed"), std::string::npos) << r.plan->refusal();

    // 3 cm further out, with a block between the pads for them to close on (a plan closing on air
    // is refused by its own check).
    goal.object_points_W = wall(0.084);
    for (double x = 0.35; x <= 0.37 + 1e-9; x += 0.003)
        for (double y = -0.02; y <= 0.02 + 1e-9; y += 0.003)
            for (double z = -0.12; z <= -0.04 + 1e-9; z += 0.003) goal.object_points_W.emplace_back(x, y, z);
    const robot::PlanResult clear = robot::planGrasp(model, goal, o);
    ASSERT_TRUE(clear.plan) << clear.plan.reason();
    const auto check = std::find_if(clear.plan->checks.begin(), clear.plan->checks.end(),
                                    [](const robot::PlanCheck& c) { return c.name == "fingers_clear_object"; });
    ASSERT_NE(check, clear.plan->checks.end());
    EXPECT_TRUE(check->ok) << check->value << " at " << check->detail;
}

// The object's surface is known but lies beside the pads, not between them: whatever the planner
// tries, the hand would close on air. Such a plan is refused with that reason (it was once marked
// safe and sent, and the sim then found the pads closing on nothing).
TEST(Plan, APlanWhosePadsWouldCloseOnAirIsRefused) {
    const robot::HiroModel model = robot::HiroModel::load();
    robot::GraspGoal goal = topGrasp({0.36, 0.0, -0.05}, 0.04);
    for (double x = 0.44; x <= 0.47 + 1e-9; x += 0.003)  // a block 8 cm in front of the target
        for (double y = -0.015; y <= 0.015 + 1e-9; y += 0.003)
            for (double z = -0.12; z <= -0.06 + 1e-9; z += 0.003) goal.object_points_W.emplace_back(x, y, z);
    const robot::PlanResult r = robot::planGrasp(model, goal);
    ASSERT_TRUE(r.plan) << r.plan.reason();
    EXPECT_FALSE(r.plan->closes_on_surface);
    EXPECT_FALSE(r.plan->safe());
    EXPECT_NE(r.plan->refusal().find("pads_close_on_object failed"), std::string::npos) << r.plan->refusal();
    EXPECT_NE(r.plan->refusal().find("close on air"), std::string::npos) << r.plan->refusal();

    // The same grasp with the block between the pads closes on it and passes.
    goal.object_points_W.clear();
    for (double x = 0.35; x <= 0.37 + 1e-9; x += 0.003)
        for (double y = -0.015; y <= 0.015 + 1e-9; y += 0.003)
            for (double z = -0.12; z <= -0.04 + 1e-9; z += 0.003) goal.object_points_W.emplace_back(x, y, z);
    const robot::PlanResult on_block = robot::planGrasp(model, goal);
    ASSERT_TRUE(on_block.plan) << on_block.plan.reason();
    EXPECT_TRUE(on_block.plan->closes_on_surface);
    EXPECT_TRUE(on_block.plan->safe()) << on_block.plan->refusal();
}

// Approaching along +x far out on the robot's right, the right wrist does not reach the grasp as
// mapped but does turned half a turn about the approach axis: the same grasp, the pads swapped.
TEST(Plan, AGraspReachedOnlyWithTheGripperTurnedHalfATurnIsPlannedTurned) {
    const robot::HiroModel model = robot::HiroModel::load();
    robot::GraspGoal goal;
    goal.X_WT.linear() = grasping::gripperRotation(Eigen::Vector3d::UnitX(), 1);
    goal.X_WT.translation() = Eigen::Vector3d(0.35, -0.20, -0.06);
    goal.X_WA = goal.X_WT;
    goal.X_WA.translation() -= Eigen::Vector3d(0.05, 0, 0);
    goal.width_m = 0.04;
    goal.c1_W = goal.X_WT.translation() - 0.02 * goal.X_WT.linear().col(1);
    goal.c2_W = goal.X_WT.translation() + 0.02 * goal.X_WT.linear().col(1);
    robot::PlanOptions o;
    o.arm = robot::ArmChoice::Right;
    o.tilt_step_deg = 0.0;
    const robot::PlanResult r = robot::planGrasp(model, goal, o);
    ASSERT_TRUE(r.plan) << r.plan.reason();
    const robot::Plan& plan = *r.plan;
    ASSERT_TRUE(plan.safe()) << plan.refusal();
    EXPECT_TRUE(plan.gripper_turned);
    const Eigen::Isometry3d X = model.forward(plan.arm, waypoint(plan, "close").q);
    const Eigen::Vector3d pad1 = X * robot::padCentreL(plan.close_width_m, 0),
                          pad2 = X * robot::padCentreL(plan.close_width_m, 1);
    const Eigen::Vector3d y_T = goal.X_WT.linear().col(1);
    EXPECT_GT(y_T.dot(pad1 - pad2), 0.0) << "pad 1 on C2's side";
    EXPECT_LT(robot::padsOffContactLine(pad1, pad2, goal.c1_W, goal.c2_W), 1e-3);
    const robot::Plan back = robot::planFromJson(robot::planToJson(plan), "plan.json");
    EXPECT_TRUE(back.gripper_turned);
}

TEST(Plan, OutOfReachIsNoPlanWithTheDistance) {
    const robot::HiroModel model = robot::HiroModel::load();
    const robot::PlanResult r = robot::planGrasp(model, topGrasp({1.2, 0.0, 0.0}, 0.05));
    EXPECT_FALSE(r.plan);
    EXPECT_NE(r.plan.reason().find("out of reach by"), std::string::npos) << r.plan.reason();
    ASSERT_EQ(r.attempts.size(), 2u) << "auto tries both arms";
}

TEST(Plan, AFailedCheckIsRefusedWithItsFigure) {
    const robot::HiroModel model = robot::HiroModel::load();
    robot::PlanOptions o;
    o.speed_fraction = 3.0;  // timed at three times the joints' speed limits
    o.min_segment_s = 0.0;
    o.tilt_step_deg = 0.0;
    const robot::PlanResult r = robot::planGrasp(model, topGrasp({0.36, 0.05, -0.05}, 0.05), o);
    ASSERT_TRUE(r.plan) << r.plan.reason();
    EXPECT_FALSE(r.plan->safe());
    EXPECT_NE(r.plan->refusal().find("speed_limits failed: 3"), std::string::npos) << r.plan->refusal();
    const robot::PlanResult too_wide = robot::planGrasp(model, topGrasp({0.36, 0.0, -0.05}, 0.2));
    EXPECT_FALSE(too_wide.plan) << "wider than the gripper opens";
    EXPECT_NE(too_wide.plan.reason().find("200.0 mm wide"), std::string::npos) << too_wide.plan.reason();
    robot::GraspGoal nan_width = topGrasp({0.36, 0.0, -0.05}, 0.05);
    nan_width.width_m = std::nan("");
    EXPECT_THROW(robot::planGrasp(model, nan_width), InputError);
}

TEST(Plan, CliSaysWhyAndDispatchRefusesAnUnsafePlan) {
    test::TempDir tmp;
    const robot::HiroModel model = robot::HiroModel::load();
    grasping::GraspMapping g;
    g.human_type = 7;
    g.robot_type = 5;
    const robot::GraspGoal far = topGrasp({1.2, 0.0, 0.0}, 0.05);
    g.X_WA = far.X_WA, g.X_WT = far.X_WT, g.c1_W = far.c1_W, g.c2_W = far.c2_W, g.width_m = far.width_m;
    writeJsonFileAtomic(tmp / "far.json", grasping::graspToJson(g));
    const auto unreachable = test::runCli("plan " + (tmp / "far.json").string());
    EXPECT_EQ(unreachable.exit_code, 3) << unreachable.output;
    EXPECT_NE(unreachable.output.find("out of reach by"), std::string::npos) << unreachable.output;

    // A plan that failed a check (written by the planner as refused) is not dispatched anywhere.
    robot::PlanOptions o;
    o.speed_fraction = 3.0;
    o.min_segment_s = 0.0;
    o.tilt_step_deg = 0.0;
    const robot::PlanResult r = robot::planGrasp(model, topGrasp({0.36, 0.05, -0.05}, 0.05), o);
    ASSERT_TRUE(r.plan);
    writeJsonFileAtomic(tmp / "plan.json", robot::planToJson(*r.plan));
    for (const std::string& to : std::vector<std::string>{"sim", "file:" + (tmp / "out").string()}) {
        const auto d = test::runCli("dispatch " + (tmp / "plan.json").string() + " --to " + to);
        EXPECT_EQ(d.exit_code, 3) << to << ": " << d.output;
        EXPECT_NE(d.output.find("speed_limits"), std::string::npos) << d.output;
    }
    EXPECT_FALSE(fs::exists(tmp / "out")) << "nothing written for a refused plan";
    EXPECT_EQ(test::runCli("plan " + (tmp / "missing.json").string()).exit_code, 1);
}

class Reproduce : public test::EglTest {};

// Demonstrated at one pose, planned for the same object turned and moved in another recording.
TEST_F(Reproduce, DemonstrationCarriedToAnotherPoseIsPlannedAndHeldInSim) {
    struct Case {
        const char* object;
        int type;
        Eigen::Vector3d demo_pose, scene_pose;
    };
    const Case cases[] = {{"bottle", 1, {0.36, 0.0, 0.0}, {0.40, 0.10, 0.0}},
                          {"mug", 4, {0.36, 0.0, 0.0}, {0.36, 0.12, -35.0}}};
    const robot::HiroModel model = robot::HiroModel::load();
    for (const Case& c : cases) {
        SCOPED_TRACE(std::string(c.object) + " " + std::to_string(c.type));
        test::TempDir tmp;
        synth::DemoOptions demo;
        demo.object = c.object;
        demo.human_type = c.type;
        demo.seed = 300 + c.type;
        demo.object_pose = c.demo_pose;
        synth::generateDemonstration(demo, tmp / "demo");
        synth::DemoOptions scene_options = demo;
        scene_options.with_hand = false;
        scene_options.frames = 6;
        scene_options.object_pose = c.scene_pose;
        synth::generateDemonstration(scene_options, tmp / "scene");

        // The grasp mapped from the demonstration's truth (perception's own figures are observe's
        // tests), at the object pose the marker gives: what this test checks is the carrying to the
        // pose seen in the other recording, the plan and the simulation.
        const perception::Observation o = perception::observeRecording(tmp / "demo");
        ASSERT_EQ(o.status, perception::ObservationStatus::Ok) << o.message;
        const auto pose = pipeline::objectPoseOfDemonstration(rgbd::RecordingReader(tmp / "demo"), o);
        ASSERT_TRUE(pose) << pose.reason();
        grasping::MappingInput input = grasping::mappingInputFromTruth(readJsonFile(tmp / "demo" / "truth.json"),
                                                                       "truth.json");
        input.X_WO = pose->X_WO;
        const auto mapped = grasping::mapGrasp(input);
        ASSERT_TRUE(mapped) << mapped.reason();
        const pipeline::SceneObservation scene = pipeline::observeScene(tmp / "scene");
        const auto goal = pipeline::goalInScene(*mapped, &scene);
        ASSERT_TRUE(goal) << goal.reason();

        // Truth at the new pose: the demonstration's truth carried by the true object poses.
        const nlohmann::json truth = readJsonFile(tmp / "demo" / "truth.json");
        const nlohmann::json scene_truth = readJsonFile(tmp / "scene" / "truth.json");
        const JsonReader t(truth, "truth.json"), st(scene_truth, "scene truth.json");
        const Eigen::Isometry3d carry = st.pose("X_WO") * t.pose("X_WO").inverse();
        const Eigen::Vector3d direction = carry.linear() * t.vector3("approach_direction_W").normalized();
        const Eigen::Vector3d target = carry * t.vector3("target_position_W");
        EXPECT_LT(std::acos(std::min(1.0, goal->X_WT.linear().col(0).dot(direction))) * 180.0 / M_PI, 3.0);
        EXPECT_LT((goal->X_WT.translation() - target).norm(), 0.01);
        EXPECT_LT(std::abs(goal->width_m - t.number("grasp_width_m")), 0.003);
        EXPECT_EQ(goal->object, c.object) << "the scene's marker names the object";

        const robot::PlanResult planned = robot::planGrasp(model, *goal);
        ASSERT_TRUE(planned.plan) << planned.plan.reason();
        ASSERT_TRUE(planned.plan->safe()) << planned.plan->refusal();
        const dispatch::SimResult sim = dispatch::simulatePlan(model, *planned.plan);
        EXPECT_TRUE(sim.ok) << sim.summary;
        EXPECT_GT(sim.object_points_between, 0);
        EXPECT_NEAR(sim.lifted_m, 0.10, 0.005);
    }
}

// A rim pinched from the side at the near corner of the dish's demonstration area: the hand hides no
// part of the dish from the camera. It is rendered (the truth's contacts are the surface the fingers
// touch), observed with the object points nearest the resting hand as candidates (marked so), mapped,
// planned and held.
TEST_F(Reproduce, AHandThatHidesNothingIsObservedMappedPlannedAndHeld) {
    test::TempDir tmp;
    synth::DemoOptions demo;
    demo.object = "dish";
    demo.human_type = 5;
    demo.seed = 2;
    demo.object_pose = {0.32, -0.08, -20.0};
    const nlohmann::json truth = synth::generateDemonstration(demo, tmp / "demo");
    ASSERT_EQ(truth.at("occluded_object_points").get<int>(), 0) << "the case this test is about";
    EXPECT_EQ(truth.at("contacts_from").get<std::string>(), "touched surface");

    const rgbd::RecordingReader reader(tmp / "demo", rgbd::FrameCaching::Keep);
    const pipeline::DemonstrationObservation d = pipeline::observeDemonstration(reader, {}, nullptr);
    ASSERT_TRUE(d.ok()) << d.observation.message;
    const perception::Observation& o = d.observation;
    ASSERT_GT(o.contact_count, 0);
    EXPECT_TRUE(o.contacts_nearest_hand);
    EXPECT_EQ(observationFileJson(d).at("contact_candidates").at("rule").get<std::string>(), "nearest the hand");
    EXPECT_TRUE(std::any_of(d.notes.begin(), d.notes.end(), [](const pipeline::ObservationNote& n) {
        return n.text.find("hides no part of the object") != std::string::npos;
    }));
    // The candidates lie where the fingers touch: their box within 2 cm of the true contacts' box.
    const JsonReader t(truth, "truth.json");
    const JsonReader touched = t.child("occluded_extremes_W");
    const Eigen::Vector3d truth_mid = 0.5 * (touched.vector3("min") + touched.vector3("max"));
    EXPECT_LT((0.5 * (o.contact_min_W + o.contact_max_W) - truth_mid).norm(), 0.02);

    const auto mapped = grasping::mapGrasp(pipeline::mappingInputOf(d, "demo", 5));
    ASSERT_TRUE(mapped) << mapped.reason();
    EXPECT_LT((mapped->X_WT.translation() - t.vector3("target_position_W")).norm(), 0.02);
    const pipeline::SceneObservation scene = pipeline::observeScene(reader, o);
    const auto goal = pipeline::goalInScene(*mapped, &scene);
    ASSERT_TRUE(goal) << goal.reason();
    const robot::HiroModel model = robot::HiroModel::load();
    const robot::PlanResult planned = robot::planGrasp(model, *goal);
    ASSERT_TRUE(planned.plan) << planned.plan.reason();
    ASSERT_TRUE(planned.plan->safe()) << planned.plan->refusal();
    const dispatch::SimResult sim = dispatch::simulatePlan(model, *planned.plan);
    EXPECT_TRUE(sim.ok) << sim.summary;
    EXPECT_NEAR(sim.lifted_m, 0.10, 0.005);
}

// A taught grasp swept over the table: held where it was demonstrated, out of reach where the
// carried target lies further from both shoulders than the arm's links reach (the analytic bound),
// and every held pose within that bound of the arm that took it. The CLI writes the same map.
TEST_F(Reproduce, ReachabilityMapHoldsWhereDemonstratedAndEndsWhereTheArmsDo) {
    test::TempDir tmp;
    synth::DemoOptions demo;
    demo.object = "bottle";
    demo.human_type = 4;
    demo.seed = 310;
    demo.object_pose = {0.34, 0.0, 0.0};
    const nlohmann::json truth = synth::generateDemonstration(demo, tmp / "demo");
    grasping::MappingInput input = grasping::mappingInputFromTruth(truth, "truth.json");
    input.X_WO = JsonReader(truth, "truth.json").pose("X_WO");
    auto mapped = grasping::mapGrasp(input);
    ASSERT_TRUE(mapped) << mapped.reason();
    mapped->object = "bottle";

    pipeline::ReachabilityOptions o;
    o.x_min_m = 0.34, o.x_max_m = 0.94, o.step_m = 0.30;  // 0.34, 0.64, 0.94
    o.y_min_m = 0.0, o.y_max_m = 0.0;
    o.yaw_offsets_deg = {0.0, 30.0};
    const robot::HiroModel model = robot::HiroModel::load();
    int progress_calls = 0;
    const pipeline::ReachabilityMap map = pipeline::reachabilityMap(model, *mapped, o, [&](int done, int total) {
        ++progress_calls;
        EXPECT_LE(done, total);
        return true;
    });
    ASSERT_EQ(map.columns, 3);
    ASSERT_EQ(map.rows, 1);
    ASSERT_EQ(map.poses.size(), 6u);
    EXPECT_EQ(progress_calls, 6);
    const pipeline::ReachabilityPose& at_demo = map.poses[0];
    EXPECT_NEAR(at_demo.x_m, 0.34, 1e-9);
    EXPECT_TRUE(at_demo.held) << at_demo.outcome << ": " << at_demo.detail;
    for (const pipeline::ReachabilityPose& p : map.poses) {
        SCOPED_TRACE(p.x_m);
        // The target where this pose carries it, against each shoulder.
        Eigen::Isometry3d X_WO = *mapped->X_WO;
        X_WO.linear() = Eigen::AngleAxisd(p.yaw_offset_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) * X_WO.linear();
        X_WO.translation().head<2>() = Eigen::Vector2d(p.x_m, p.y_m);
        const Eigen::Vector3d target = grasping::carryGrasp(*mapped, X_WO).X_WT.translation();
        bool within_some_arm = false;
        for (robot::Arm arm : {robot::Arm::Left, robot::Arm::Right})
            within_some_arm |= (target - model.shoulderW(arm)).norm() <= model.maxReachM(arm);
        if (!within_some_arm) {
            EXPECT_EQ(p.outcome, "out of reach") << p.detail;
        }
        if (p.held) {
            const robot::Arm arm = p.arm == "left" ? robot::Arm::Left : robot::Arm::Right;
            EXPECT_LE((target - model.shoulderW(arm)).norm(), model.maxReachM(arm));
        }
    }
    EXPECT_FALSE(map.poses[4].held) << "0.94 m out is beyond both arms";
    EXPECT_TRUE(map.complete);
    const pipeline::ReachabilityMap stopped = pipeline::reachabilityMap(model, *mapped, o,
                                                                        [](int done, int) { return done < 2; });
    EXPECT_FALSE(stopped.complete);
    EXPECT_EQ(stopped.poses.size(), 2u) << "the sweep stops where its caller says";
    const nlohmann::json doc = pipeline::reachabilityToJson(map);
    EXPECT_EQ(doc.at("held").get<int>(), map.held());
    int counted = 0;
    for (const auto& [outcome, n] : doc.at("outcomes").items()) counted += n.get<int>();
    EXPECT_EQ(counted, 6);

    writeJsonFileAtomic(tmp / "grasp.json", grasping::graspToJson(*mapped));
    const auto cli = test::runCli("reach " + (tmp / "grasp.json").string() + " --x 0.34 0.34 --y 0 0 --yaw 0 --out " +
                                  (tmp / "map").string());
    ASSERT_EQ(cli.exit_code, 0) << cli.output;
    EXPECT_NE(cli.output.find("held at 1 of 1 poses"), std::string::npos) << cli.output;
    EXPECT_EQ(readJsonFile(tmp / "map" / "reach.json").at("poses_tried").get<int>(), 1);
    EXPECT_FALSE(readImageFile(tmp / "map" / "reach.png").empty());
    // A grasp with no object pose cannot be carried: one line, exit 1.
    grasping::GraspMapping no_pose = *mapped;
    no_pose.X_WO.reset();
    writeJsonFileAtomic(tmp / "no_pose.json", grasping::graspToJson(no_pose));
    const auto refused = test::runCli("reach " + (tmp / "no_pose.json").string());
    EXPECT_EQ(refused.exit_code, 1) << refused.output;
    EXPECT_NE(refused.output.find("no object pose"), std::string::npos) << refused.output;
}

// `teach` on a project of one demonstration and one scene of the same object moved: the report, the
// files of every stage and the grasp held in simulation.
TEST_F(Reproduce, TeachWritesTheReportAndHoldsTheGrasp) {
    test::TempDir tmp;
    const fs::path project = tmp / "project";
    synth::DemoOptions demo;
    demo.object = "bottle";
    demo.human_type = 4;
    demo.seed = 108;
    synth::generateDemonstration(demo, project / "recordings" / "bottle_4");
    synth::DemoOptions scene = demo;
    scene.with_hand = false;
    scene.frames = 6;
    scene.object_pose = {0.40, 0.10, 20.0};
    synth::generateDemonstration(scene, project / "recordings" / "bottle_moved");
    const nlohmann::json doc = {
        {"format", "grasp-studio-project"},
        {"version", 1},
        {"name", "teach-test"},
        {"database", "hands.sqlite"},
        {"recordings",
         {{{"name", "bottle_4"}, {"path", "recordings/bottle_4"}, {"generator", nullptr}},
          {{"name", "bottle_moved"}, {"path", "recordings/bottle_moved"}, {"generator", nullptr}}}}};
    writeJsonFileAtomic(project / "project.json", doc);

    const auto missing = test::runCli("teach " + project.string() + " --out " + (tmp / "out").string());
    EXPECT_EQ(missing.exit_code, 1) << missing.output;
    EXPECT_NE(missing.output.find("hands.sqlite"), std::string::npos)
        << "names the missing database: " << missing.output;

    ASSERT_EQ(test::runCli("db init " + (project / "hands.sqlite").string()).exit_code, 0);
    const auto seeded = test::runCli("db seed " + (project / "hands.sqlite").string() + " --per-type 10");
    ASSERT_EQ(seeded.exit_code, 0) << seeded.output;
    const auto teach = test::runCli("teach " + project.string() + " --out " + (tmp / "out").string() + " --reach");
    ASSERT_EQ(teach.exit_code, 0) << teach.output;
    const nlohmann::json report = readJsonFile(tmp / "out" / "report.json");
    ASSERT_EQ(report["cases"].size(), 1u) << teach.output;
    const nlohmann::json& c = report["cases"][0];
    EXPECT_EQ(c["scene"], "bottle_moved");
    EXPECT_EQ(c["human_type"], 4) << "recognised through observe";
    EXPECT_TRUE(c["sim_ok"].get<bool>()) << c.dump(2);
    EXPECT_LT(c["direction_error_deg"].get<double>(), 3.0);
    for (const char* f : {"observation.json", "grasp.json", "plan.json", "sim.json", "reach.json", "observe.png",
                          "map.png", "plan.png", "reach.png"})
        EXPECT_TRUE(fs::exists(tmp / "out" / "bottle_4" / f)) << f;
    // The sweep holds the grasp where it was demonstrated, so somewhere on the table.
    EXPECT_GE(c["reach_held"].get<int>(), 1) << c.dump(2);
    EXPECT_EQ(c["reach_poses"].get<int>(),
              readJsonFile(tmp / "out" / "bottle_4" / "reach.json")["poses_tried"].get<int>());
    EXPECT_TRUE(fs::exists(tmp / "out" / "report.html"));
}

// The paper's eleven cases as the demo project has them (the README's main job): teach observes each
// demonstration, recognises its type, maps it, carries it to its object's moved and turned pose,
// plans and simulates; the figures against the synthetic truth carried by the true object poses.
// This is issue 6's fixed set. Where the demo project is not rendered here (a fresh clone), it is
// prepared in a temporary folder first (about a minute).
TEST_F(Reproduce, DemoProjectCasesReproducedAtTheMovedPoses) {
    const fs::path demo = fs::path(GRASP_SOURCE_DIR) / "projects" / "demo";
    const char* cases[] = {"box_7",  "box_8",    "box_9",    "dish_2",   "dish_3", "dish_5",
                           "dish_6", "bottle_1", "bottle_4", "kettle_7", "mug_4"};
    test::TempDir tmp;
    fs::path project = demo;
    bool rendered = fs::exists(demo / "hand_poses.sqlite");
    for (const char* object : {"box", "dish", "bottle", "kettle", "mug"})
        rendered = rendered && fs::exists(demo / "recordings" / (std::string(object) + "_moved") / "truth.json");
    for (const char* c : cases) rendered = rendered && fs::exists(demo / "recordings" / c / "truth.json");
    if (!rendered) {
        project = tmp / "demo";
        fs::create_directories(project);
        fs::copy_file(demo / "project.json", project / "project.json");
        const auto prepared = test::runCli("prepare " + project.string());
        ASSERT_EQ(prepared.exit_code, 0) << prepared.output;
    }
    const auto teach = test::runCli("teach " + project.string() + " --out " + (tmp / "out").string());
    ASSERT_EQ(teach.exit_code, 0) << teach.output;
    const nlohmann::json report = readJsonFile(tmp / "out" / "report.json");
    ASSERT_EQ(report["cases"].size(), std::size(cases)) << teach.output;

    // Every target is within 1 cm and every width within 3 mm: the bounds, for every case.
    std::vector<double> directions;
    for (const nlohmann::json& c : report["cases"]) {
        const std::string name = c["demonstration"];
        SCOPED_TRACE(name);
        EXPECT_EQ(c["human_type"], c["human_type_truth"]) << "recognised through observe";
        ASSERT_TRUE(c["sim_ok"].get<bool>()) << c.dump(2);
        EXPECT_NE(c["scene"], name) << "planned at another pose of the object";
        directions.push_back(c["direction_error_deg"].get<double>());
        EXPECT_LE(c["target_error_m"].get<double>(), 0.01);
        EXPECT_LE(c["width_error_m"].get<double>(), 0.003);
    }
    ASSERT_FALSE(directions.empty());
    std::nth_element(directions.begin(), directions.begin() + directions.size() / 2, directions.end());
    EXPECT_LE(directions[directions.size() / 2], 3.0) << "median approach direction error, degrees";
}
