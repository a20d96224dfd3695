#include "handpose/hand_model.h"

#include <algorithm>
#include <cmath>

namespace grasp::handpose {
namespace {

using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Vector3d;

// Proportions for scale 1 (virtual-kinect.md): hand length 18.5 cm, breadth 8.4 cm across the
// knuckles, the middle finger's proximal phalanx 4.5 cm, phalanges 1 : 0.6 : 0.45.
constexpr double kPalmLength = 0.095;
constexpr double kPalmRadius = 0.0125;  // half the palm's thickness
struct FingerLayout {
    Vector3d mcp_H;   // knuckle position, right hand
    double proximal;  // phalanx lengths, metres
    double radius;    // at the knuckle; tapers towards the tip
};
const FingerLayout kFingers[4] = {
    {{0.091, 0.029, 0.0}, 0.041, 0.0095},   // index
    {{0.095, 0.009, 0.0}, 0.045, 0.0098},   // middle
    {{0.090, -0.011, 0.0}, 0.042, 0.0092},  // ring
    {{0.081, -0.030, 0.0}, 0.033, 0.0082},  // little
};
const Vector3d kThumbCmc_H(0.022, 0.026, -0.010);
constexpr double kThumbLengths[3] = {0.044, 0.032, 0.027};  // metacarpal, proximal, distal

Matrix3d rotY(double a) { return AngleAxisd(a, Vector3d::UnitY()).toRotationMatrix(); }
Matrix3d rotZ(double a) { return AngleAxisd(a, Vector3d::UnitZ()).toRotationMatrix(); }
Matrix3d rotX(double a) { return AngleAxisd(a, Vector3d::UnitX()).toRotationMatrix(); }

}  // namespace

void HandPose::clampToLimits() {
    for (auto& f : fingers) {
        f.spread = std::clamp(f.spread, -0.35, 0.35);
        f.mcp = std::clamp(f.mcp, -0.2, M_PI / 2);
        f.pip = std::clamp(f.pip, 0.0, 1.92);
        f.dip = std::clamp(f.dip, 0.0, 1.40);
    }
    thumb.cmc_abduction = std::clamp(thumb.cmc_abduction, 0.0, 1.0);
    thumb.cmc_flexion = std::clamp(thumb.cmc_flexion, -0.2, 1.0);
    thumb.mcp = std::clamp(thumb.mcp, 0.0, 1.0);
    thumb.ip = std::clamp(thumb.ip, 0.0, 1.4);
}

Eigen::Vector3d graspCenterH(const HandShape& shape) {
    return shape.scale * Vector3d(0.55 * kPalmLength, 0.0, -kPalmRadius - 0.022);
}

PosedHand::PosedHand(const HandShape& shape, const HandPose& pose) {
    const double s = shape.scale;
    const double mirror = shape.left ? -1.0 : 1.0;  // the left hand is the right one mirrored in y
    auto local = [&](const Vector3d& p_H) { return Vector3d(p_H.x(), mirror * p_H.y(), p_H.z()); };
    const Eigen::Isometry3d& X = pose.X_WH;
    auto toW = [&](const Vector3d& p_H) { return Vector3d(X * p_H); };
    auto add = [&](HandPart part, int chain, const Vector3d& a_H, const Vector3d& b_H, double ra, double rb) {
        capsules_.push_back({part, chain, toW(a_H), toW(b_H), ra, rb});
    };

    // Palm: capsules from the wrist to each knuckle plus one across the knuckles and one across the
    // heel of the hand; neighbours overlap, so their union is a smooth slab.
    const Vector3d wrist_ulnar = local(s * Vector3d(0.012, -0.022, 0.0));
    const Vector3d wrist_radial = local(s * Vector3d(0.012, 0.020, 0.0));
    for (int i = 0; i < 4; ++i) {
        const Vector3d mcp = local(s * kFingers[i].mcp_H);
        const Vector3d base = wrist_ulnar + (wrist_radial - wrist_ulnar) * (1.0 - i / 3.0);
        add(HandPart::Palm, -1, base, mcp, s * kPalmRadius, s * 0.0108);
    }
    add(HandPart::Palm, -1, local(s * kFingers[0].mcp_H), local(s * kFingers[3].mcp_H), s * 0.0108, s * 0.0100);
    add(HandPart::Palm, -1, wrist_radial, wrist_ulnar, s * 0.0135, s * 0.0135);
    // Thenar eminence: the thumb's base muscle.
    add(HandPart::Palm, -1, local(s * Vector3d(0.015, 0.018, -0.004)), local(s * kThumbCmc_H), s * 0.0135, s * 0.012);

    // Fingers: MCP (spread about z, flexion about y), PIP and DIP (flexion about y).
    for (int i = 0; i < 4; ++i) {
        const FingerAngles& f = pose.fingers[i];
        const double len[3] = {s * kFingers[i].proximal, s * kFingers[i].proximal * 0.60,
                               s * kFingers[i].proximal * 0.45};
        const double r0 = s * kFingers[i].radius;
        const double radii[4] = {r0, r0 * 0.90, r0 * 0.82, r0 * 0.74};
        Vector3d p = s * kFingers[i].mcp_H;
        Matrix3d R = rotZ(f.spread) * rotY(f.mcp);
        const double flex[3] = {0.0, f.pip, f.dip};
        for (int j = 0; j < 3; ++j) {
            if (j > 0) R = R * rotY(flex[j]);
            const Vector3d q = p + R * Vector3d(len[j], 0, 0);
            add(HandPart::Finger, i, local(p), local(q), radii[j], radii[j + 1]);
            p = q;
        }
    }

    // Thumb: its base points out from the palm towards the radial side, turned to face the fingers.
    {
        const ThumbAngles& t = pose.thumb;
        Matrix3d R = rotZ(0.75) * rotX(-0.9) * rotZ(t.cmc_abduction) * rotY(t.cmc_flexion);
        Vector3d p = s * kThumbCmc_H;
        const double radii[4] = {s * 0.0120, s * 0.0105, s * 0.0095, s * 0.0085};
        const double flex[3] = {0.0, t.mcp, t.ip};
        for (int j = 0; j < 3; ++j) {
            if (j > 0) R = R * rotY(flex[j]);
            const Vector3d q = p + R * Vector3d(s * kThumbLengths[j], 0, 0);
            add(HandPart::Thumb, 4, local(p), local(q), radii[j], radii[j + 1]);
            p = q;
        }
    }

    // Forearm: a short bare wrist, then the sleeve with a slightly wider cuff.
    const Vector3d wrist_W = toW(Vector3d::Zero());
    const Vector3d f = pose.forearm_dir_W.normalized();
    capsules_.push_back({HandPart::WristSkin, -1, wrist_W, wrist_W + s * 0.03 * f, s * 0.026, s * 0.027});
    capsules_.push_back({HandPart::Sleeve, -1, wrist_W + s * 0.03 * f, wrist_W + s * 0.24 * f, s * 0.034, s * 0.040});

    grasp_center_W_ = toW(local(graspCenterH(shape)));
}

geometry::TriangleMesh PosedHand::meshOf(bool sleeve, double detail) const {
    geometry::TriangleMesh out;
    for (const auto& c : capsules_) {
        if ((c.part == HandPart::Sleeve) != sleeve) continue;
        out.append(geometry::CapsuleSolid(c.a, c.b, c.ra, c.rb).mesh(detail));
    }
    return out;
}

geometry::TriangleMesh PosedHand::skinMesh(double detail) const { return meshOf(false, detail); }
geometry::TriangleMesh PosedHand::sleeveMesh(double detail) const { return meshOf(true, detail); }

std::vector<geometry::CollisionSphere> PosedHand::spheres(int chain, double spacing) const {
    std::vector<geometry::CollisionSphere> out;
    for (const auto& c : capsules_) {
        if (c.part == HandPart::Sleeve) continue;
        if (chain != -2 && c.chain != chain) continue;
        const auto s = geometry::capsuleSpheres(c.a, c.b, c.ra, c.rb, spacing);
        out.insert(out.end(), s.begin(), s.end());
    }
    return out;
}

}  // namespace grasp::handpose
