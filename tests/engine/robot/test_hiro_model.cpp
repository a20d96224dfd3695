// HIRO's model against the fact sheet (../shared/docs/hiro.md): the init-pose FK reference of both
// JOINT5 offsets, the published IK reachability grid for both arms, the gripper width formula.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "robot/gripper.h"
#include "robot/hiro_model.h"
#include "robot/ik.h"
#include "support/temp_dir.h"

using namespace grasp;
using namespace grasp::robot;

namespace {

// The hand pointing down (hironx test_hironx_ik.py): JOINT5_Link's x up, fingers (-x) down.
Eigen::Isometry3d handDown(double x, double y, double z) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() << 0, 0, -1, 0, 1, 0, 1, 0, 0;
    X.translation() = Eigen::Vector3d(x, y, z);
    return X;
}

}  // namespace

TEST(HiroModel, UrdfHasTheFifteenBodyJointsAndFourFingerJointsPerHand) {
    const HiroModel m = HiroModel::load();
    int body = 0, hand = 0;
    for (const auto& j : m.allJoints()) {
        if (j.name.find("HAND") != std::string::npos) ++hand;
        else ++body;
    }
    EXPECT_EQ(body, 15);
    EXPECT_EQ(hand, 8);
    // Limits and speeds of the .dae (hiro.md 1.1), not the converter's 0.5 rad/s placeholder.
    const auto& l = m.armJoints(Arm::Left);
    EXPECT_EQ(l[2].name, "LARM_JOINT2");
    EXPECT_NEAR(l[2].lower_rad, -2.75762, 1e-5);
    EXPECT_NEAR(l[2].upper_rad, 0.0, 1e-9);
    EXPECT_NEAR(l[2].velocity_rad_s, 3.9968, 1e-4);
    EXPECT_NEAR(l[3].lower_rad, -2.87979, 1e-5);
    EXPECT_NEAR(l[3].upper_rad, 1.8326, 1e-4);
    EXPECT_NEAR(l[5].velocity_rad_s, 5.23599, 1e-5);
    EXPECT_NEAR(m.armJoints(Arm::Right)[1].lower_rad, -2.44346, 1e-5);
}

TEST(HiroModel, InitPoseFkMatchesTheFactSheetWithBothJoint5Offsets) {
    const HiroModel a = HiroModel::load();  // default -0.040
    EXPECT_DOUBLE_EQ(a.options().joint5_offset_x_m, -0.040);
    const Eigen::Vector3d p = a.forward(Arm::Left, initPose(Arm::Left)).translation();
    EXPECT_NEAR(p.x(), 0.3256, 5e-4);
    EXPECT_NEAR(p.y(), 0.1824, 5e-4);
    EXPECT_NEAR(p.z(), 0.0746, 5e-4);
    HiroModelOptions o;
    o.joint5_offset_x_m = -0.047;
    const HiroModel b = HiroModel::load(o);
    EXPECT_NEAR(b.forward(Arm::Left, initPose(Arm::Left)).translation().z(), 0.0676, 5e-4);
    // The right arm is the mirror image.
    const Eigen::Vector3d r = a.forward(Arm::Right, initPose(Arm::Right)).translation();
    EXPECT_NEAR(r.x(), p.x(), 1e-9);
    EXPECT_NEAR(r.y(), -p.y(), 1e-9);
    EXPECT_NEAR(r.z(), p.z(), 1e-9);
    // At the init pose the wrist link is about Ry(-90 deg): its x up, the fingers (-x) down.
    const Eigen::Matrix3d R = a.forward(Arm::Left, initPose(Arm::Left)).linear();
    EXPECT_GT(R.col(0).z(), 0.95);
}

TEST(HiroModel, JacobianMatchesFiniteDifferences) {
    const HiroModel m = HiroModel::load();
    ArmJoints q;
    q << 0.3, -0.5, -1.2, 0.4, 0.6, -0.2;
    const auto J = m.jacobian(Arm::Left, q);
    const double h = 1e-6;
    for (int k = 0; k < 6; ++k) {
        ArmJoints q2 = q;
        q2[k] += h;
        const Eigen::Vector3d dp = (m.forward(Arm::Left, q2).translation() - m.forward(Arm::Left, q).translation()) / h;
        EXPECT_LT((dp - J.block<3, 1>(0, k)).norm(), 1e-5) << "joint " << k;
    }
}

TEST(HiroModel, ReachabilityGridOfHironxIkTestWithinATenthOfAMillimetre) {
    const HiroModel m = HiroModel::load();
    for (Arm arm : {Arm::Left, Arm::Right}) {
        const double s = arm == Arm::Left ? 1.0 : -1.0;
        for (double x : {0.22, 0.32})
            for (double y : {-0.005, 0.095, 0.195, 0.295})
                for (double z : {0.005, 0.105, 0.205}) {
                    const Eigen::Isometry3d target = handDown(x, s * y, z);
                    const IkResult r = solveIk(m, arm, target);
                    ASSERT_TRUE(r.ok) << armName(arm) << " (" << x << ", " << s * y << ", " << z << "): " << r.reason;
                    // Independent check: FK of the solution, and the limits.
                    const Eigen::Isometry3d X = m.forward(arm, r.q);
                    EXPECT_LT((X.translation() - target.translation()).norm(), 1e-4);
                    EXPECT_LT(Eigen::AngleAxisd(X.linear() * target.linear().transpose()).angle(), 1e-3);
                    for (int k = 0; k < 6; ++k) {
                        EXPECT_GE(r.q[k], m.armJoints(arm)[k].lower_rad);
                        EXPECT_LE(r.q[k], m.armJoints(arm)[k].upper_rad);
                    }
                }
    }
}

TEST(HiroModel, UnreachableTargetsSayWhy) {
    const HiroModel m = HiroModel::load();
    // 1.2 m in front of the waist: far beyond the arm.
    const IkResult far = solveIk(m, Arm::Left, handDown(1.2, 0.2, 0.1));
    EXPECT_FALSE(far.ok);
    EXPECT_NE(far.reason.find("out of reach by"), std::string::npos) << far.reason;
    // Within the reach bound but behind the robot's back with the hand down: no solution, with the
    // miss in mm and deg.
    const IkResult behind = solveIk(m, Arm::Left, handDown(-0.35, 0.15, 0.0));
    EXPECT_FALSE(behind.ok);
    EXPECT_NE(behind.reason.find("misses by"), std::string::npos) << behind.reason;
    EXPECT_GT(behind.position_error_m + behind.orientation_error_rad, 1e-4);
}

TEST(HiroModel, MissingOrBrokenUrdfNamesTheFile) {
    HiroModelOptions o;
    o.urdf = "/nonexistent/hiro.urdf";
    try {
        HiroModel::load(o);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/hiro.urdf"), std::string::npos);
    }
    test::TempDir dir("hiro-urdf");
    const auto path = dir / "bad.urdf";
    std::ofstream(path) << "<robot name=\"x\"><link name=\"WAIST\"/></robot>\n";
    o.urdf = path;
    try {
        HiroModel::load(o);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("bad.urdf"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("CHEST_JOINT0"), std::string::npos) << e.what();
    }
}

TEST(Gripper, WidthFormulaOfHironxClient) {
    // HandOpen: 100 mm, theta ~ +0.946 rad; HandClose: 0 mm, theta ~ -0.392 rad (hiro.md 1.2).
    EXPECT_NEAR(*fingerAngleForWidth(0.100), 0.946, 1e-3);
    EXPECT_NEAR(*fingerAngleForWidth(0.0), -0.392, 1e-3);
    // theta = asin((w/2 + 3 - 19) / 41.9) at 50 mm, by hand: asin(9/41.9).
    EXPECT_NEAR(*fingerAngleForWidth(0.050), std::asin(9.0 / 41.9), 1e-12);
    // 115.8 mm is the widest (theta = 90 deg); beyond it and below 0 there is no angle.
    EXPECT_NEAR(*fingerAngleForWidth(0.1158), M_PI / 2, 1e-6);
    EXPECT_FALSE(fingerAngleForWidth(0.1159));
    EXPECT_FALSE(fingerAngleForWidth(-0.001));
    const auto a = *handAnglesForWidth(0.06);
    EXPECT_DOUBLE_EQ(a[0], -a[1]);
    EXPECT_DOUBLE_EQ(a[0], -a[2]);
    EXPECT_DOUBLE_EQ(a[0], a[3]);
    EXPECT_NEAR(widthForFingerAngle(*fingerAngleForWidth(0.0734)), 0.0734, 1e-12);
}

TEST(Gripper, GraspFrameIsAHalfTurnOfTheWristLinkAboutY) {
    const Eigen::Isometry3d X = X_LG();
    // The gripper's x (approach) is the link's -x (the fingers), its y (closing) the link's y.
    EXPECT_LT((X.linear().col(0) - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-12);
    EXPECT_LT((X.linear().col(1) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
    EXPECT_NEAR(X.linear().determinant(), 1.0, 1e-12);
    EXPECT_LT(X.translation().x(), -0.05);  // between the finger pads, beyond the pivots
}
