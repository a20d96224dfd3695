// The camera on HIRO's head through our URDF and the mount setting, against the virtual Kinect's own
// arithmetic from hiro.md's joint table (synth/kinect_model.cpp), and the neck joints found back
// from a camera pose.
#include <cmath>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "robot/head_camera.h"
#include "synth/kinect_model.h"

using namespace grasp;
using namespace grasp::robot;

namespace {

double angleDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return Eigen::AngleAxisd(a * b.transpose()).angle() * 180.0 / M_PI;
}

}  // namespace

TEST(HeadCamera, TheModelsHeadAgreesWithTheVirtualKinectsAtEveryNeckPose) {
    const HiroModel model = HiroModel::load();
    for (double yaw : {-1.2, -0.4, 0.0, 0.3, 1.2})
        for (double pitch : {-0.3, 0.0, 0.7, 1.2}) {
            synth::HeadCamera kinect;
            kinect.head_yaw_rad = yaw;
            kinect.head_pitch_rad = pitch;
            const Eigen::Isometry3d expected = kinect.X_WC();
            const Eigen::Isometry3d got = headCameraPose(model, {yaw, pitch});
            EXPECT_LT((got.translation() - expected.translation()).norm(), 1e-9) << yaw << " " << pitch;
            EXPECT_LT(angleDeg(got.linear(), expected.linear()), 1e-7) << yaw << " " << pitch;
        }
}

TEST(HeadCamera, TheNeckJointsAreFoundBackFromTheCameraPose) {
    const HiroModel model = HiroModel::load();
    CameraMount tilted;
    tilted.position_m = {0.07, 0.01, 0.15};
    tilted.rpy_deg = {1.5, -2.0, 0.5};
    for (const CameraMount& mount : {CameraMount{}, tilted})
        for (double yaw : {-1.0, 0.0, 0.45})
            for (double pitch : {0.2, 1.1}) {
                const Outcome<HeadJoints> q = headJointsForCamera(model, headCameraPose(model, {yaw, pitch}, mount),
                                                                  mount);
                ASSERT_TRUE(q) << q.reason();
                EXPECT_NEAR(q->yaw_rad, yaw, 1e-6);
                EXPECT_NEAR(q->pitch_rad, pitch, 1e-6);
            }
    // A camera on a tripod beside the robot: no neck pose gives it, and the reason says how far off.
    Eigen::Isometry3d tripod = headCameraPose(model, {0.2, 0.9});
    tripod.translation() += Eigen::Vector3d(0.3, 0.1, 0.0);
    const Outcome<HeadJoints> none = headJointsForCamera(model, tripod);
    ASSERT_FALSE(none);
    EXPECT_NE(none.reason().find("mm and"), std::string::npos) << none.reason();
}

TEST(HeadCamera, NeckAnglesOutsideTheLimitsAndBadMountsAreRefused) {
    const HiroModel model = HiroModel::load();
    try {
        headCameraPose(model, {0.0, 1.3});
        FAIL() << "a pitch past the limit was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("HEAD_JOINT1"), std::string::npos) << e.what();
    }
    EXPECT_THROW(parseCameraMount("0.08,0,x", "--camera-mount"), InputError);
    EXPECT_THROW(parseCameraMount("0.08,0", "--camera-mount"), InputError);
    const CameraMount m = parseCameraMount("0.05,0,0.1,0,5,0", "--camera-mount");
    EXPECT_DOUBLE_EQ(m.rpy_deg.y(), 5.0);
}
