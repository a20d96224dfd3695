// HIRO's two-finger servo hand (hiro.md 1.2): the published width formula and the one fixed
// transform between our gripper frame G and the wrist link xARM_JOINT5_Link (L).
#pragma once

#include <array>
#include <optional>

#include <Eigen/Geometry>

namespace grasp::robot {

constexpr double kGripperMaxWidthM = 0.1158;  ///< 2 (41.9 + 19 - 3) mm
constexpr double kHandOpenWidthM = 0.100;     ///< HandOpen
constexpr double kProximalM = 0.0419, kDistalM = 0.019, kSafetyM = 0.003;
constexpr double kFingerPivotXM = -0.0299;  ///< x of the fingers' pivots in xARM_JOINT5_Link
/// A finger as a capsule of this radius, for the planner's and the simulation's collision tests.
constexpr double kFingerRadiusM = 0.006;
/// A distal pad's face: half its length along the finger and half its width across it.
constexpr double kPadHalfLengthM = 0.5 * kDistalM, kPadHalfWidthM = 0.010;

/// Per-finger servo angle for a width: theta = asin((w/2 + 3 - 19) / 41.9), w in mm (hironx_client's
/// hand_width2angles). No value (nullopt) outside 0..115.8 mm, as the client returns None.
std::optional<double> fingerAngleForWidth(double width_m);
/// The four servo-level angles (theta, -theta, -theta, theta) of xHAND_JOINT0..3, rad.
std::optional<std::array<double, 4>> handAnglesForWidth(double width_m);
/// The width a finger angle gives (the formula's inverse), metres.
double widthForFingerAngle(double theta_rad);

/// X_LG: the gripper frame G (x along the fingers towards the object, y the closing axis, z = x
/// cross y) in xARM_JOINT5_Link, whose fingers point along -x and close along y. G is x_G = -x_L,
/// y_G = y_L, z_G = -z_L (a half turn about y_L), its origin between the finger pads: the
/// pivots (0.0299 m) + the proximal segment (0.0419 m) + half the distal pad (0.010 m) along -x_L.
/// Written here once; every conversion between grasp frames and the wrist link uses it.
Eigen::Isometry3d X_LG();
constexpr double kGraspFrameDepthM = -kFingerPivotXM + kProximalM + 0.010;

/// The centre of a pad's face in L at a width: finger 0 on -y_L (it takes C1), finger 1 on +y_L (C2).
/// The pads sit shallower than X_LG()'s origin as the fingers open (the proximal segment swings by
/// the finger angle): at 100 mm about 1 cm.
Eigen::Vector3d padCentreL(double width_m, int finger);
/// X_LG with its origin at the closed pads' centre for `closed_width_m`: the wrist pose that puts
/// the pads, not the nominal grasp point, at a target.
Eigen::Isometry3d X_LGForWidth(double closed_width_m);

/// One finger in L at a width as a capsule chain pivot -> knuckle -> tip, its axis `radius_m`
/// outside the pad face (so the capsule's inner surface is the face). Finger 0 on -y_L, 1 on +y_L.
struct FingerSegments {
    Eigen::Vector3d pivot, knuckle, tip;
};
std::array<FingerSegments, 2> fingerSegmentsL(double width_m, double radius_m);

/// How far the closed pads end from the contact line C1-C2: the larger of the two pad centres'
/// distances from that segment. Where the object is thinner than the width Table I gives (a
/// dish's rim pinched at a tilt, a kettle's handle), the pads stop on its surface, inside the
/// contacts: they still grip where the hand did.
double padsOffContactLine(const Eigen::Vector3d& pad1_W, const Eigen::Vector3d& pad2_W, const Eigen::Vector3d& c1_W,
                          const Eigen::Vector3d& c2_W);
/// Whether p lies within `radius_m` of either finger's segments (p in L).
bool insideFingers(const std::array<FingerSegments, 2>& fingers, const Eigen::Vector3d& p_L, double radius_m);

/// The finger tips' points in L for a width (two per finger: pad front and back, for clearance
/// checks), metres. Assumes the width is valid.
std::array<Eigen::Vector3d, 4> fingerTipPointsL(double width_m);

}  // namespace grasp::robot
