// Mapping (engine/grasp/mapping): the robust line fit, the gripper frames of the six robot types,
// Table I in paper and oriented mode, grasp.json and observation.json, on analytic cases.
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "core/errors.h"
#include "grasp/grasp_types.h"
#include "grasp/mapping.h"

using namespace grasp;
using namespace grasp::grasping;
using Eigen::Vector3d;

namespace {

double angleDeg(const Vector3d& a, const Vector3d& b) {
    return std::acos(std::max(-1.0, std::min(1.0, a.normalized().dot(b.normalized())))) * 180.0 / M_PI;
}

// A straight approach from `from` to `to` in n frames with tremor, plus a few wild outliers.
std::vector<TrackPoint> track(const Vector3d& from, const Vector3d& to, int n, double noise_m, int outliers,
                              unsigned seed = 7) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> g(0.0, noise_m);
    std::vector<TrackPoint> t;
    for (int i = 0; i < n; ++i) {
        const double s = double(i) / (n - 1);
        t.push_back({10 + i, from + s * (to - from) + Vector3d(g(rng), g(rng), g(rng))});
    }
    for (int k = 0; k < outliers; ++k) t[3 + 5 * k].p_W += Vector3d(0.08, -0.06, 0.07);
    return t;
}

std::vector<Vector3d> points(const std::vector<TrackPoint>& t) {
    std::vector<Vector3d> p;
    for (const auto& x : t) p.push_back(x.p_W);
    return p;
}

}  // namespace

TEST(LineFit, RejectsOutliersAndOrientsWithTheTrack) {
    const Vector3d a(0.10, 0.05, 0.02), b(0.33, -0.01, -0.03);
    const auto t = track(a, b, 30, 0.002, 4);
    const auto fit = fitLine(points(t));
    ASSERT_TRUE(fit);
    EXPECT_LT(angleDeg(fit->direction_W, b - a), 1.0);
    EXPECT_EQ(fit->inliers, 26);
    for (int k = 0; k < 4; ++k) EXPECT_FALSE(fit->inlier[3 + 5 * k]);
    EXPECT_LT(fit->rms_m, 0.004);
    // The same points in reverse order: the direction turns round.
    auto r = points(t);
    std::reverse(r.begin(), r.end());
    EXPECT_LT(angleDeg(fitLine(r)->direction_W, a - b), 1.0);
    // A plain least-squares line through all points would be pulled off by the outliers.
    Vector3d c = Vector3d::Zero();
    for (const auto& p : points(t)) c += p;
    c /= t.size();
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const auto& p : points(t)) C += (p - c) * (p - c).transpose();
    const Vector3d plain = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvectors().col(2);
    EXPECT_GT(std::min(angleDeg(plain, b - a), angleDeg(-plain, b - a)), 2.0);
}

TEST(LineFit, NoLineFromTooFewPointsOrAStillHand) {
    EXPECT_FALSE(fitLine({Vector3d(0, 0, 0), Vector3d(0.1, 0, 0), Vector3d(0.2, 0, 0)}));
    const auto still = track(Vector3d(0.3, 0, 0), Vector3d(0.305, 0, 0), 20, 0.001, 0);
    EXPECT_FALSE(fitLine(points(still)));
}

TEST(GripperFrame, AxesOfTheSixRobotTypes) {
    // Human types 1, 2, 4, 5, 7, 8 give robot types 1..6.
    for (int human : {1, 2, 4, 5, 7, 8}) {
        const int type = robotType(human);
        const Vector3d a = approachDirectionW(approachGroup(human));
        const Eigen::Matrix3d R = gripperRotation(a, type);
        EXPECT_LT((R.col(0) - a).norm(), 1e-12) << type;
        EXPECT_LT((R.col(1) - closingAxisW(type)).norm(), 1e-12) << type;
        EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
        EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    }
    // Oblique: y stays in the plane of x and the closing axis, orthogonal to x.
    const Eigen::Matrix3d R = gripperRotation(Vector3d(1, 0.3, -0.2), 1);
    EXPECT_NEAR(R.col(0).dot(R.col(1)), 0.0, 1e-12);
    EXPECT_NEAR(R.col(2).dot(Vector3d::UnitY()), 0.0, 1e-12);
}

TEST(Mapping, PaperModeOnABoxGraspedFromAbove) {
    // Human type 7 (z group, neutral) -> robot type 5: T (x_ave, y_ave, z_min), W = y_max - y_min.
    MappingInput in;
    in.human_type = 7;
    in.track_W = track(Vector3d(0.36, 0.0, 0.20), Vector3d(0.36, 0.0, 0.02), 25, 0.0015, 2);
    in.candidates_W = {Vector3d(0.31, -0.0375, -0.117), Vector3d(0.41, 0.0375, -0.02)};
    const MappingResult r = mapGrasp(in);
    ASSERT_TRUE(r) << r.reason();
    const GraspMapping& g = *r;
    EXPECT_EQ(g.robot_type, 5);
    EXPECT_LT(angleDeg(g.X_WA.linear().col(0), -Vector3d::UnitZ()), 1.0);
    EXPECT_LT((g.X_WA.translation() - in.track_W.back().p_W).norm(), 1e-12);
    EXPECT_LT((g.X_WT.translation() - Vector3d(0.36, 0.0, -0.117)).norm(), 1e-9);
    EXPECT_LT((g.X_WT.linear() - g.X_WA.linear()).norm(), 1e-12);
    EXPECT_NEAR(g.width_m, 0.075, 1e-9);
    EXPECT_LT((g.c2_W - g.c1_W - Vector3d(0, 0.075, 0)).norm(), 1e-9);
    // The closing axis of the frame is the axis C1 -> C2.
    EXPECT_LT(angleDeg(g.X_WT.linear().col(1), g.c2_W - g.c1_W), 1.0);
}

TEST(Mapping, TrackPointsAfterTheApproachStageAreIgnored) {
    MappingInput in;
    in.human_type = 1;
    in.track_W = track(Vector3d(0.10, 0.0, 0.0), Vector3d(0.30, 0.0, 0.0), 20, 0.001, 0);
    in.approach_end_frame = in.track_W.back().frame;
    for (int i = 1; i <= 15; ++i) in.track_W.push_back({in.approach_end_frame + i, Vector3d(0.30, 0.0, -0.01 * i)});
    in.candidates_W = {Vector3d(0.32, -0.03, -0.1), Vector3d(0.35, 0.03, 0.05)};
    const auto r = mapGrasp(in);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->track_points, 20);
    EXPECT_LT(angleDeg(r->X_WA.linear().col(0), Vector3d::UnitX()), 1.0);
}

TEST(Mapping, OrientedModeEqualsPaperModeForAxisAlignedApproachesAndFollowsAnObliqueOne) {
    const Extremes box{Vector3d(0.32, -0.04, -0.11), Vector3d(0.38, 0.03, -0.02)};
    for (int human : {1, 2, 4, 5, 7, 8}) {
        MappingInput in;
        in.human_type = human;
        const Vector3d a = approachDirectionW(approachGroup(human));
        in.track_W = track(Vector3d(0.35, 0.0, -0.06) - 0.25 * a, Vector3d(0.35, 0.0, -0.06) - 0.05 * a, 20, 0.0, 0);
        in.candidates_W = box;
        MappingOptions paper, oriented;
        oriented.mode = MappingMode::Oriented;
        const auto p = mapGrasp(in, paper), o = mapGrasp(in, oriented);
        ASSERT_TRUE(p && o);
        EXPECT_LT((p->X_WT.translation() - o->X_WT.translation()).norm(), 1e-9) << human;
        EXPECT_LT((p->c1_W - o->c1_W).norm(), 1e-9) << human;
        EXPECT_LT((p->c2_W - o->c2_W).norm(), 1e-9) << human;
        EXPECT_NEAR(p->width_m, o->width_m, 1e-9) << human;
    }
    // A side grasp (type 1) approached at 35 degrees of yaw on an object turned with it: in oriented
    // mode the width is the object's own 6 cm; paper mode measures it along y_W (8.4 cm).
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(35.0 * M_PI / 180.0, Vector3d::UnitZ()).toRotationMatrix();
    MappingInput in;
    in.human_type = 1;
    in.track_W = track(Rz * Vector3d(-0.20, 0, 0), Rz * Vector3d(-0.03, 0, 0), 20, 0.0, 0);
    for (double x : {0.0, 0.06})
        for (double y : {-0.03, 0.03})
            for (double z : {-0.05, 0.05}) in.candidate_points_W.push_back(Rz * Vector3d(x, y, z));
    in.candidates_W = {Vector3d::Constant(1e9), Vector3d::Constant(-1e9)};
    for (const auto& p : in.candidate_points_W)
        in.candidates_W.min = in.candidates_W.min.cwiseMin(p), in.candidates_W.max = in.candidates_W.max.cwiseMax(p);
    MappingOptions oriented;
    oriented.mode = MappingMode::Oriented;
    const auto o = mapGrasp(in, oriented), p = mapGrasp(in);
    ASSERT_TRUE(o && p);
    EXPECT_NEAR(o->width_m, 0.06, 1e-9);
    EXPECT_LT((o->X_WT.translation() - Rz * Vector3d(0.06, 0, 0)).norm(), 1e-9);
    EXPECT_GT(std::abs(p->width_m - 0.06), 0.01);
}

TEST(Mapping, NoResultWithAReason) {
    MappingInput in;
    in.source = "obs.json";
    in.human_type = 4;
    in.track_W = track(Vector3d(0.3, -0.3, 0), Vector3d(0.3, -0.29, 0), 10, 0.0005, 0);
    in.candidates_W = {Vector3d(0.3, -0.1, -0.1), Vector3d(0.33, -0.05, -0.05)};
    const auto r = mapGrasp(in);
    EXPECT_FALSE(r);
    EXPECT_NE(r.reason().find("gives no line"), std::string::npos) << r.reason();
    EXPECT_NE(r.reason().find("obs.json"), std::string::npos) << r.reason();
    // The same short track where the observation found its frames unreliable (a hand nearer than
    // the sensor's range): paper mode takes the type's axis; not when the motion goes elsewhere.
    in.track_unreliable = true;
    const auto from_type = mapGrasp(in);
    ASSERT_TRUE(from_type) << from_type.reason();
    EXPECT_TRUE(from_type->line_from_type);
    EXPECT_NEAR(from_type->X_WA.linear().col(0).dot(Vector3d::UnitY()), 1.0, 1e-9);
    in.track_W = track(Vector3d(0.3, -0.3, 0), Vector3d(0.315, -0.3, 0), 10, 0.0005, 0);  // 1.5 cm along +x
    EXPECT_FALSE(mapGrasp(in));
    EXPECT_FALSE(mapGrasp(in, MappingOptions{MappingMode::Oriented}));
    in.track_unreliable = false;
    // A type-1 grasp (along +x) whose hand came down (-z): paper mode refuses, oriented mode maps.
    in.human_type = 1;
    in.track_W = track(Vector3d(0.3, -0.07, 0.15), Vector3d(0.3, -0.07, -0.05), 20, 0.0005, 0);
    const auto disagree = mapGrasp(in);
    EXPECT_FALSE(disagree);
    EXPECT_NE(disagree.reason().find("90 deg from the +x axis"), std::string::npos) << disagree.reason();
    MappingOptions oriented;
    oriented.mode = MappingMode::Oriented;
    EXPECT_TRUE(mapGrasp(in, oriented));
    in.human_type = 10;
    EXPECT_THROW(mapGrasp(in), InputError);
}

TEST(Mapping, ObservationJsonAndGraspJson) {
    nlohmann::json obs = {
        {"format", "grasp-studio-observation"},
        {"version", 1},
        {"approach_end_frame", 29},
        {"hand_track_W", nlohmann::json::array()},
        {"recognition", {{"human_type", 4}, {"robot_type", 3}}},
        {"contact_candidates", {{"count", 120}, {"min_W", {0.33, -0.06, -0.09}}, {"max_W", {0.37, -0.04, -0.04}}}},
        {"X_WO", {{"position", {0.36, 0.0, -0.12}}, {"rotation", {std::cos(0.2), 0, 0, std::sin(0.2)}}}},
    };
    for (const auto& tp : track(Vector3d(0.35, -0.35, -0.06), Vector3d(0.35, -0.10, -0.06), 20, 0.001, 0))
        obs["hand_track_W"].push_back({tp.frame, tp.p_W.x(), tp.p_W.y(), tp.p_W.z()});
    const MappingInput in = mappingInputFromObservation(obs, "o.json");
    EXPECT_EQ(in.human_type, 4);
    ASSERT_TRUE(in.X_WO);
    const auto r = mapGrasp(in);
    ASSERT_TRUE(r);
    const nlohmann::json j = graspToJson(*r);
    for (const char* k : {"format", "version", "human_type", "robot_type", "mode", "approach_frame_W", "target_frame_W",
                          "contact_points_W", "width_m", "approach_frame_O", "target_frame_O"})
        EXPECT_TRUE(j.contains(k)) << k;
    const GraspMapping back = graspFromJson(j, "g.json");
    EXPECT_LT((back.X_WT.matrix() - r->X_WT.matrix()).norm(), 1e-9);
    EXPECT_NEAR(back.width_m, r->width_m, 1e-12);
    ASSERT_TRUE(back.X_WO);
    // Carried to a moved and turned object, the grasp keeps its pose in O.
    Eigen::Isometry3d X_WO2 = Eigen::Isometry3d::Identity();
    X_WO2.translate(Vector3d(0.40, 0.12, -0.12)).rotate(Eigen::AngleAxisd(0.9, Vector3d::UnitZ()));
    const GraspMapping moved = carryGrasp(back, X_WO2);
    EXPECT_LT(((X_WO2.inverse() * moved.X_WT).matrix() - (back.X_WO->inverse() * back.X_WT).matrix()).norm(), 1e-9);
    EXPECT_NEAR((moved.c2_W - moved.c1_W).norm(), back.width_m, 1e-9);

    // Errors name the file and the field.
    nlohmann::json bad = obs;
    bad["recognition"] = nullptr;
    try {
        mappingInputFromObservation(bad, "o.json");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("o.json: field 'recognition'"), std::string::npos) << e.what();
    }
    EXPECT_EQ(mappingInputFromObservation(bad, "o.json", 7).human_type, 7);  // --type
    bad = obs;
    bad["contact_candidates"]["max_W"] = {0.3, 0.1};
    try {
        mappingInputFromObservation(bad, "o.json");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("contact_candidates.max_W"), std::string::npos) << e.what();
    }
}
