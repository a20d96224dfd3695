#include "robot/hiro_model.h"

#include "core/assets.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <urdf_parser/urdf_parser.h>

#include "core/errors.h"

namespace fs = std::filesystem;

namespace grasp::robot {
namespace {

constexpr double kDeg = M_PI / 180.0;

KDL::Frame toKdl(const urdf::Pose& p) {
    double x, y, z, w;
    p.rotation.getQuaternion(x, y, z, w);
    return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w), KDL::Vector(p.position.x, p.position.y, p.position.z));
}

Eigen::Isometry3d toEigen(const KDL::Frame& f) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) X.linear()(r, c) = f.M(r, c);
        X.translation()[r] = f.p[r];
    }
    return X;
}

// A revolute URDF joint as kdl_parser builds it: the joint at its origin (or `origin` in its place),
// its axis in the parent frame.
KDL::Segment kdlSegment(const urdf::Joint& j, const urdf::Pose* origin = nullptr) {
    const KDL::Frame F = toKdl(origin ? *origin : j.parent_to_joint_origin_transform);
    const KDL::Vector axis(j.axis.x, j.axis.y, j.axis.z);
    return KDL::Segment(j.child_link_name, KDL::Joint(j.name, F.p, F.M * axis, KDL::Joint::RotAxis), F);
}

ArmJoints mirrored(const ArmJoints& left) {
    ArmJoints q = left;  // R has J0, J3 and J5 sign-flipped (hiro.md section 2)
    q[0] = -q[0], q[3] = -q[3], q[5] = -q[5];
    return q;
}

}  // namespace

std::string armName(Arm arm) { return arm == Arm::Left ? "left" : "right"; }
std::string armPrefix(Arm arm) { return arm == Arm::Left ? "LARM" : "RARM"; }

fs::path robotAssetsDir() { return assetsDir("robots"); }

ArmJoints initPose(Arm arm) {
    ArmJoints l;
    l << 0.6, 0, -100, -15.2, 9.4, -3.2;
    l *= kDeg;
    return arm == Arm::Left ? l : mirrored(l);
}
ArmJoints factoryInitPose(Arm) {
    ArmJoints q;
    q << 0, 0, -130 * kDeg, 0, 0, 0;
    return q;
}
ArmJoints resetPose(Arm) {
    ArmJoints q;
    q << 0, -40 * kDeg, -90 * kDeg, 0, 0, 0;
    return q;
}

struct HiroModel::Impl {
    HiroModelOptions options;
    std::vector<JointInfo> all;
    std::array<std::array<JointInfo, 6>, 2> arm_joints;
    std::array<KDL::Chain, 2> chains;  // CHEST_JOINT0_Link -> xARM_JOINT5_Link
    KDL::Chain head;                   // CHEST_JOINT0_Link -> HEAD_JOINT1_Link
    std::array<JointInfo, 2> head_joints;
    Eigen::Isometry3d X_WChest = Eigen::Isometry3d::Identity();
    std::array<Eigen::Vector3d, 2> shoulder_W;
    std::array<double, 2> reach{};
};

HiroModel HiroModel::load(const HiroModelOptions& options) {
    auto impl = std::make_shared<Impl>();
    impl->options = options;
    const fs::path file = options.urdf.empty() ? robotAssetsDir() / "hiro" / "hiro.urdf" : options.urdf;
    impl->options.urdf = file;
    std::ifstream in(file);
    if (!in) throw InputError(file.string() + ": cannot open the robot model");
    std::stringstream text;
    text << in.rdbuf();
    const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text.str());
    if (!model) throw InputError(file.string() + ": not a valid URDF");
    const std::string f = file.string();

    for (const auto& [name, j] : model->joints_) {
        (void)name;
        if (j->type != urdf::Joint::REVOLUTE) continue;
        if (!j->limits) throw InputError(f + ": joint '" + j->name + "' has no <limit>");
        impl->all.push_back({j->name, j->limits->lower, j->limits->upper, j->limits->velocity});
    }
    auto joint = [&](const std::string& name) {
        const urdf::JointConstSharedPtr j = model->getJoint(name);
        if (!j) throw InputError(f + ": joint '" + name + "' is missing");
        if (j->type != urdf::Joint::REVOLUTE || !j->limits)
            throw InputError(f + ": joint '" + name + "' must be revolute with a <limit>");
        return j;
    };

    const urdf::JointConstSharedPtr chest = joint("CHEST_JOINT0");
    if (chest->parent_link_name != "WAIST") throw InputError(f + ": CHEST_JOINT0's parent must be WAIST");
    {
        const KDL::Frame F = toKdl(chest->parent_to_joint_origin_transform);
        const KDL::Vector a(chest->axis.x, chest->axis.y, chest->axis.z);
        impl->X_WChest = toEigen(F * KDL::Frame(KDL::Rotation::Rot(a, options.chest_rad)));
    }
    std::string head_parent = "CHEST_JOINT0_Link";
    for (int k = 0; k < 2; ++k) {
        const std::string name = "HEAD_JOINT" + std::to_string(k);
        const urdf::JointConstSharedPtr j = joint(name);
        if (j->parent_link_name != head_parent)
            throw InputError(f + ": joint '" + name + "' must have parent '" + head_parent + "' (has '" +
                             j->parent_link_name + "')");
        impl->head.addSegment(kdlSegment(*j));
        impl->head_joints[k] = {name, j->limits->lower, j->limits->upper, j->limits->velocity};
        head_parent = j->child_link_name;
    }
    for (int side = 0; side < 2; ++side) {
        const std::string prefix = armPrefix(side == 0 ? Arm::Left : Arm::Right);
        KDL::Chain& chain = impl->chains[side];
        std::string parent = "CHEST_JOINT0_Link";
        for (int k = 0; k < 6; ++k) {
            const std::string name = prefix + "_JOINT" + std::to_string(k);
            const urdf::JointConstSharedPtr j = joint(name);
            if (j->parent_link_name != parent)
                throw InputError(f + ": joint '" + name + "' must have parent '" + parent + "' (has '" +
                                 j->parent_link_name + "')");
            urdf::Pose origin = j->parent_to_joint_origin_transform;
            if (k == 5) origin.position.x = options.joint5_offset_x_m;  // the named setting
            chain.addSegment(kdlSegment(*j, &origin));
            impl->arm_joints[side][k] = {name, j->limits->lower, j->limits->upper, j->limits->velocity};
            parent = j->child_link_name;
        }
        if (parent != prefix + "_JOINT5_Link")
            throw InputError(f + ": " + prefix + "_JOINT5 must lead to " + prefix + "_JOINT5_Link");
        // Shoulder point and a reach bound: the sum of the segment lengths after the shoulder.
        double reach = 0.0;
        for (int k = 1; k < 6; ++k) reach += chain.getSegment(k).getFrameToTip().p.Norm();
        impl->shoulder_W[side] = impl->X_WChest * toEigen(chain.getSegment(0).pose(0.0)).translation();
        impl->reach[side] = reach;
    }
    HiroModel m;
    m.impl_ = impl;
    return m;
}

const HiroModelOptions& HiroModel::options() const { return impl_->options; }
const std::array<JointInfo, 6>& HiroModel::armJoints(Arm arm) const { return impl_->arm_joints[int(arm)]; }
const std::vector<JointInfo>& HiroModel::allJoints() const { return impl_->all; }
Eigen::Vector3d HiroModel::shoulderW(Arm arm) const { return impl_->shoulder_W[int(arm)]; }
double HiroModel::maxReachM(Arm arm) const { return impl_->reach[int(arm)]; }
Eigen::Isometry3d HiroModel::X_WChest() const { return impl_->X_WChest; }

const std::array<JointInfo, 2>& HiroModel::headJoints() const { return impl_->head_joints; }

Eigen::Isometry3d HiroModel::headPose(double yaw_rad, double pitch_rad) const {
    const KDL::Frame F = impl_->head.getSegment(0).pose(yaw_rad) * impl_->head.getSegment(1).pose(pitch_rad);
    return impl_->X_WChest * toEigen(F);
}

Eigen::Isometry3d HiroModel::forward(Arm arm, const ArmJoints& q) const {
    const KDL::Chain& chain = impl_->chains[int(arm)];
    KDL::Frame F = KDL::Frame::Identity();
    for (int k = 0; k < 6; ++k) F = F * chain.getSegment(k).pose(q[k]);
    return impl_->X_WChest * toEigen(F);
}

std::array<Eigen::Isometry3d, 6> HiroModel::linkPoses(Arm arm, const ArmJoints& q) const {
    const KDL::Chain& chain = impl_->chains[int(arm)];
    std::array<Eigen::Isometry3d, 6> out;
    KDL::Frame F = KDL::Frame::Identity();
    for (int k = 0; k < 6; ++k) {
        F = F * chain.getSegment(k).pose(q[k]);
        out[k] = impl_->X_WChest * toEigen(F);
    }
    return out;
}

Eigen::Matrix<double, 6, 6> HiroModel::jacobian(Arm arm, const ArmJoints& q) const {
    KDL::ChainJntToJacSolver solver(impl_->chains[int(arm)]);
    KDL::JntArray jq(6);
    for (int k = 0; k < 6; ++k) jq(k) = q[k];
    KDL::Jacobian J(6);
    solver.JntToJac(jq, J);  // base frame (chest), reference point at the tip
    Eigen::Matrix<double, 6, 6> out;
    const Eigen::Matrix3d R = impl_->X_WChest.linear();
    for (int c = 0; c < 6; ++c) {
        const Eigen::Vector3d v(J(0, c), J(1, c), J(2, c)), w(J(3, c), J(4, c), J(5, c));
        out.block<3, 1>(0, c) = R * v;
        out.block<3, 1>(3, c) = R * w;
    }
    return out;
}

}  // namespace grasp::robot
