// The virtual Kinect against independent measurements: with noise off, the truth agrees with what
// the rendered frames show (skin pixels, the ArUco marker seen by OpenCV); with noise on, the depth
// on the table follows the published noise model; the final grasps do not interpenetrate; golden
// images of each object in its grasp; `synth` is deterministic.
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <tuple>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"
#include "core/json_fields.h"
#include "render/gl_context.h"
#include "rgbd/organized_cloud.h"
#include "rgbd/recording.h"
#include "support/egl_fixture.h"
#include "support/golden_image.h"
#include "support/temp_dir.h"
#include "synth/demonstration.h"
#include "synth/kinect_model.h"
#include "synth/objects.h"

namespace fs = std::filesystem;
using namespace grasp;
using namespace grasp::synth;
using grasp::handpose::forearmDirection;
using grasp::handpose::handOrientation;
using grasp::handpose::HandShape;
using grasp::handpose::PosedHand;
using grasp::handpose::withinWristBend;

namespace {

class VirtualKinect : public test::EglTest {};

nlohmann::json readTruth(const fs::path& rec) { return readJsonFile(rec / "truth.json"); }

Eigen::Vector3d vec3(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

// A pixel is skin when its chromaticity matches the hand's skin colour: shading with white light
// scales r, g and b alike, so chromaticity survives it. The test scene has a grey table, so this
// simple rule is exact enough to be an independent measurement.
bool isSkin(const cv::Vec3b& bgr, const Eigen::Vector3d& skin_rgb) {
    const double sum = double(bgr[0]) + bgr[1] + bgr[2];
    if (sum < 60) return false;
    const double r = bgr[2] / sum, g = bgr[1] / sum;
    const double sr = skin_rgb.x() / skin_rgb.sum(), sg = skin_rgb.y() / skin_rgb.sum();
    return std::abs(r - sr) < 0.012 && std::abs(g - sg) < 0.012;
}

DemoOptions noiseFreeMug() {
    DemoOptions o;
    o.object = "mug";
    o.human_type = 4;
    o.seed = 7;
    o.frames = 50;
    o.noise = false;
    o.variation = 0.5;
    o.scene.table_color = {0.55f, 0.55f, 0.55f};
    return o;
}

}  // namespace

TEST_F(VirtualKinect, NoiseFreeTruthAgreesWithTheRenderedFrames) {
    test::TempDir tmp;
    const DemoOptions o = noiseFreeMug();
    generateDemonstration(o, tmp / "rec");
    const rgbd::RecordingInfo info = rgbd::validateRecording(tmp / "rec");
    const nlohmann::json truth = readTruth(tmp / "rec");
    const Eigen::Vector3d skin = vec3(truth["hand"]["skin_rgb"]);
    const rgbd::RecordingReader reader(tmp / "rec");

    std::map<int, Eigen::Vector3d> centroids;
    for (const auto& row : truth["hand_centroids_W"])
        centroids[row[0].get<int>()] = {row[1].get<double>(), row[2].get<double>(), row[3].get<double>()};
    ASSERT_GT(centroids.size(), 20u);

    // The hand's point nearest the mug, frame by frame: [frame, x, y, z, behind_m].
    std::map<int, nlohmann::json> nearest;
    for (const auto& row : truth["closest_hand_point_W"]) nearest[row[0].get<int>()] = row;
    std::map<int, double> distances;
    for (const auto& row : truth["hand_object_distance_m"]) distances[row[0].get<int>()] = row[1].get<double>();
    ASSERT_EQ(nearest.size(), distances.size());
    const ObjectModel mug = makeObject("mug");
    const Eigen::Isometry3d X_OW = JsonReader(truth, "truth.json").pose("X_WO").inverse();
    int nearest_checked = 0;

    int compared = 0;
    double worst = 0.0;
    for (int i = 0; i < info.frame_count; ++i) {
        const rgbd::RgbdFrame f = reader.readFrame(i);
        if (nearest.count(i)) {
            // The point lies on the hand's surface as far from the mug as the truth's distance, and
            // how far it lies behind what the camera sees matches the frame's depth at its pixel.
            const nlohmann::json& row = nearest[i];
            const Eigen::Vector3d p_W(row[1].get<double>(), row[2].get<double>(), row[3].get<double>());
            EXPECT_NEAR(mug.signedDistance(X_OW * p_W, false), distances[i], 0.001) << "frame " << i;
            const Eigen::Vector3d p_C = info.X_WC.inverse() * p_W;
            const auto& K = info.intrinsics;
            const Eigen::Vector2d px = K.project(p_C);
            const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
            if (!row[4].is_null() && u >= 1 && v >= 1 && u < K.width - 1 && v < K.height - 1) {
                const std::uint16_t depth = f.depth_mm.at<std::uint16_t>(v, u);
                if (depth) {
                    EXPECT_NEAR(row[4].get<double>(), std::max(0.0, p_C.z() - 0.001 * depth), 0.003) << "frame " << i;
                    ++nearest_checked;
                }
            }
        }
        const rgbd::OrganizedCloud cloud = rgbd::depthToCloudW(f.depth_mm, info.intrinsics, 0.001, info.X_WC);
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        int n = 0, skin_pixels = 0;
        for (int v = 0; v < f.color.rows; ++v)
            for (int u = 0; u < f.color.cols; ++u) {
                if (!isSkin(f.color.at<cv::Vec3b>(v, u), skin)) continue;
                ++skin_pixels;
                const Eigen::Vector3f& p = cloud.at(u, v);
                if (!rgbd::OrganizedCloud::isValid(p)) continue;
                sum += p.cast<double>();
                ++n;
            }
        if (i < o.object_only_frames) {
            EXPECT_EQ(skin_pixels, 0) << "skin seen in frame " << i << " before the hand enters";
            continue;
        }
        if (!centroids.count(i) || n < 200) continue;
        const double error = (sum / n - centroids[i]).norm();
        worst = std::max(worst, error);
        ++compared;
    }
    EXPECT_GT(compared, 15);
    EXPECT_LE(worst, 0.005) << "largest distance between the skin pixels' centroid and hand_centroids_W, m";
    EXPECT_GT(nearest_checked, 20);

    // The approach ends before the hand comes to rest, with the hand in view.
    const int end = truth["approach_end_frame"].get<int>();
    EXPECT_GT(end, o.object_only_frames);
    EXPECT_LT(end, truth["final_grasp_frames"][0].get<int>() + 1);
    EXPECT_LE(truth["max_interpenetration_m"].get<double>(), 0.002);
    EXPECT_EQ(truth["robot_type"].get<int>(), 3);
    EXPECT_EQ(truth["approach_group"].get<std::string>(), "y");
    // Table I row 3: C1 and C2 differ along x only; T is their midpoint; W is their distance.
    const Eigen::Vector3d c1 = vec3(truth["contact_points_W"][0]), c2 = vec3(truth["contact_points_W"][1]);
    EXPECT_NEAR((c2 - c1).norm(), truth["grasp_width_m"].get<double>(), 1e-9);
    EXPECT_LT((0.5 * (c1 + c2) - vec3(truth["target_position_W"])).norm(), 1e-9);
}

TEST_F(VirtualKinect, MarkerPoseFromTheColourImageMatchesTheObjectPose) {
    const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
    auto params = cv::aruco::DetectorParameters::create();
    params->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
    for (const std::string& name : objectNames()) {
        test::TempDir tmp;
        DemoOptions o;
        o.object = name;
        o.with_hand = false;
        o.frames = 1;
        o.noise = false;
        o.object_pose = {0.38, -0.05, 20.0};
        generateDemonstration(o, tmp / "rec");
        const rgbd::RecordingReader reader(tmp / "rec");
        const nlohmann::json truth = readTruth(tmp / "rec");
        const cv::Mat color = reader.readFrame(0).color;
        std::vector<std::vector<cv::Point2f>> corners;
        std::vector<int> ids;
        cv::aruco::detectMarkers(color, dictionary, corners, ids, params);
        ASSERT_EQ(ids.size(), 1u) << name << ": marker not found";
        EXPECT_EQ(ids[0], truth["marker"]["id"].get<int>());
        const auto& K = reader.info().intrinsics;
        const cv::Matx33d camera(K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
        std::vector<cv::Vec3d> rvecs, tvecs;
        const double size = truth["marker"]["size_m"].get<double>();
        cv::aruco::estimatePoseSingleMarkers(corners, size, camera, cv::noArray(), rvecs, tvecs);
        cv::Matx33d R_CM;
        cv::Rodrigues(rvecs[0], R_CM);
        Eigen::Isometry3d X_CM = Eigen::Isometry3d::Identity();
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) X_CM.linear()(r, c) = R_CM(r, c);
            X_CM.translation()[r] = tvecs[0][r];
        }
        const JsonReader marker(truth["marker"], "truth.json", "marker");
        const Eigen::Isometry3d X_WO_measured = reader.info().X_WC * X_CM * marker.pose("X_OM").inverse();
        const Eigen::Isometry3d X_WO = JsonReader(truth, "truth.json").pose("X_WO");
        const double position_error = (X_WO_measured.translation() - X_WO.translation()).norm();
        const double angle_error = Eigen::AngleAxisd(X_WO_measured.linear().transpose() * X_WO.linear()).angle();
        EXPECT_LE(position_error, 0.005) << name;
        EXPECT_LE(angle_error * 180.0 / M_PI, 2.0) << name;
        std::printf("%s marker: %.2f mm, %.2f deg\n", name.c_str(), position_error * 1000, angle_error * 180 / M_PI);
    }
}

TEST_F(VirtualKinect, TableDepthNoiseFollowsTheKinectModel) {
    test::TempDir tmp;
    DemoOptions o;
    o.object = "bottle";
    o.with_hand = false;
    o.frames = 3;
    o.noise = true;
    o.object_pose = {0.60, 0.30, 0.0};  // out of the way
    generateDemonstration(o, tmp / "rec");
    const rgbd::RecordingReader reader(tmp / "rec");
    const auto& K = reader.info().intrinsics;
    const Eigen::Isometry3d X_WC = reader.info().X_WC;
    const double table_z = o.scene.table_top_z;
    // Residuals against the exact depth of the table plane along each pixel's ray, binned by depth.
    std::map<int, std::vector<double>> residuals;  // bin = depth in cm
    std::map<int, double> expected_var;
    for (int i = 0; i < 3; ++i) {
        const cv::Mat depth = reader.readFrame(i).depth_mm;
        for (int v = 0; v < K.height; v += 2)
            for (int u = 0; u < K.width; u += 2) {
                const std::uint16_t mm = depth.at<std::uint16_t>(v, u);
                if (!mm) continue;
                const Eigen::Vector3d ray_W = X_WC.linear() * K.backProject(u, v, 1.0);
                const double z_true = (table_z - X_WC.translation().z()) / ray_W.z();
                const Eigen::Vector3d p = X_WC.translation() + z_true * ray_W;
                if ((p.head<2>() - Eigen::Vector2d(0.60, 0.30)).norm() < 0.15) continue;  // the object
                const double residual = mm / 1000.0 - z_true;
                if (std::abs(residual) > 0.02) continue;        // not the table
                const int bin = static_cast<int>(z_true * 20);  // 5 cm bins
                residuals[bin].push_back(residual);
                // Nguyen et al. 2012 (the table faces the camera at under 45 degrees, so the
                // grazing term is negligible), plus the quantisation steps: disparity (uniform,
                // step 2.85e-3 z^2) and the millimetre rounding.
                const double sigma = 0.0012 + 0.0019 * (z_true - 0.4) * (z_true - 0.4);
                const double q = 2.85e-3 * z_true * z_true;
                expected_var[bin] += sigma * sigma + q * q / 12.0 + 1e-6 / 12.0;
            }
    }
    int bins = 0;
    for (const auto& [bin, values] : residuals) {
        if (values.size() < 2000) continue;
        double mean = 0, var = 0;
        for (double r : values) mean += r;
        mean /= values.size();
        for (double r : values) var += (r - mean) * (r - mean);
        const double measured = std::sqrt(var / values.size());
        const double expected = std::sqrt(expected_var[bin] / values.size());
        EXPECT_NEAR(measured / expected, 1.0, 0.2) << "depth " << bin * 5 << ".." << bin * 5 + 5 << " cm: measured "
                                                   << measured * 1000 << " mm, model " << expected * 1000 << " mm";
        ++bins;
    }
    EXPECT_GE(bins, 3);
}

// Box 9 (from above, wrist turned) closes its thumb on the box's far side, under the back of the hand
// the camera sees; box 8's thumb comes to the near side in sight, its underside within a finger's
// thickness of the top seen. The truth says which, so a late approach end can be told from one no
// observer of the visible hand could get right.
TEST_F(VirtualKinect, TruthSaysWhetherTheCameraSeesTheHandsNearestPoint) {
    for (const auto& [type, seed, hidden] : {std::tuple{9, 102, true}, std::tuple{8, 101, false}}) {
        test::TempDir tmp;
        DemoOptions o;
        o.object = "box";
        o.human_type = type;
        o.seed = seed;
        o.object_pose = {0.52, 0.0, 0.0};
        o.noise = false;
        const nlohmann::json truth = generateDemonstration(o, tmp / "rec");
        const int end = truth["approach_end_frame"].get<int>();
        double behind = -1.0;
        for (const auto& row : truth["closest_hand_point_W"])
            if (row[0].get<int>() == end) behind = row[4].get<double>();
        std::printf("box type %d: the hand's nearest point lies %.1f mm behind what the camera sees at frame %d\n",
                    type, 1000 * behind, end);
        if (hidden) EXPECT_GT(behind, 0.05) << "type " << type << ": the thumb under the hand, at frame " << end;
        else EXPECT_LT(behind, 0.025) << "type " << type << ": the thumb in sight, at frame " << end;
    }
}

TEST_F(VirtualKinect, FinalGraspsDoNotInterpenetrate) {
    const TableScene scene;
    for (const auto& [name, type] : paperCases()) {
        const ObjectModel object = makeObject(name);
        const Eigen::Isometry3d X_WO = objectPoseW({0.36, 0.0, 15.0}, scene);
        for (std::uint64_t seed : {1, 2, 3}) {
            const FinalGrasp grasp = planFinalGrasp(object, X_WO, type, HandShape{}, seed, 1.0);
            // Check with spheres 1 mm apart, finer than the 4 mm the planner uses.
            const PosedHand hand(grasp.shape, grasp.final_pose);
            double worst = -1.0;
            for (const auto& s : hand.spheres(-2, 0.001))
                worst = std::max(worst, s.radius - object.signedDistance(X_WO.inverse() * s.center));
            EXPECT_LE(worst, 0.002) << name << " type " << type << " seed " << seed;
            // The hand really holds the object: something touches it (within 3 mm).
            EXPECT_GT(worst, -0.003) << name << " type " << type << ": the hand does not touch the object";
        }
    }
}

TEST(VirtualHand, NoWristBendsPastARightAngle) {
    // Analytic: a forearm folded back over the hand (fingers along +x, palm down) is turned to a
    // right angle in the same plane; one within reach is left alone.
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    const Eigen::Vector3d folded = withinWristBend(Eigen::Vector3d(0.9, 0.0, 0.45), R, M_PI / 2);
    EXPECT_NEAR(folded.x(), 0.0, 1e-9);
    EXPECT_NEAR(folded.z(), 1.0, 1e-9);
    const Eigen::Vector3d fine = Eigen::Vector3d(-0.8, 0.3, 0.5).normalized();
    EXPECT_LT((withinWristBend(fine, R, M_PI / 2) - fine).norm(), 1e-12);
    // Exactly back along the fingers: bent towards the back of the hand (+z of R_WH).
    EXPECT_NEAR(withinWristBend(Eigen::Vector3d::UnitX(), R, M_PI / 3).dot(Eigen::Vector3d::UnitZ()),
                std::sin(M_PI / 3), 1e-9);

    // Every type, nominal and in planned grasps with full jitter: the angle between the forearm
    // and the hand's own axis backwards stays within a right angle (types 3 and 9 used to fold
    // the sleeve back over the hand, 134 and 153 degrees).
    const TableScene scene;
    for (int type = 1; type <= 9; ++type) {
        const Eigen::Vector3d straight = -handOrientation(type).col(0);
        EXPECT_GE(forearmDirection(type).dot(straight), -1e-9) << "type " << type;
    }
    for (const auto& [name, type] : paperCases()) {
        const ObjectModel object = makeObject(name);
        const Eigen::Isometry3d X_WO = objectPoseW({0.36, 0.0, 15.0}, scene);
        for (std::uint64_t seed : {1, 2, 3, 4}) {
            const FinalGrasp grasp = planFinalGrasp(object, X_WO, type, HandShape{}, seed, 1.0);
            const Eigen::Vector3d straight = -grasp.final_pose.X_WH.linear().col(0);
            EXPECT_GE(grasp.final_pose.forearm_dir_W.normalized().dot(straight), -1e-9)
                << name << " type " << type << " seed " << seed;
        }
    }
}

TEST_F(VirtualKinect, ObjectDistancesMatchTheirMeshes) {
    // The exact distances the planner uses are zero on the surfaces the renderer draws.
    for (const std::string& name : objectNames()) {
        const ObjectModel object = makeObject(name);
        const geometry::TriangleMesh mesh = geometry::loadMesh(objectAssetsDir() / (name + ".ply"));
        // No vertex lies outside the analytic object, and nearly all lie exactly on one of its
        // solids' surfaces (the rest are the hidden inner halves of the caps that round off
        // handles and spouts, inside their own solid).
        double outside = 0.0;
        int on_surface = 0, checked = 0;
        for (size_t i = 0; i < mesh.vertices.size(); i += 3, ++checked) {
            const Eigen::Vector3d v = mesh.vertices[i].cast<double>();
            outside = std::max(outside, object.signedDistance(v));
            double nearest = 1e9;
            for (const auto& part : object.parts) nearest = std::min(nearest, std::abs(part.solid->signedDistance(v)));
            on_surface += nearest < 1e-4;
        }
        EXPECT_LT(outside, 1e-4) << name << ": mesh vertex outside the analytic object";
        EXPECT_GT(double(on_surface) / checked, 0.8) << name << ": mesh vertices off the analytic surfaces";
        EXPECT_EQ(mesh.triangles.size(), object.mesh().triangles.size())
            << name << ": assets/objects is stale; run grasp-studio assets";
    }
}

TEST_F(VirtualKinect, EachObjectInItsGraspMatchesItsGolden) {
    for (const auto& [name, type] :
         std::vector<std::pair<std::string, int>>{{"box", 7}, {"dish", 5}, {"bottle", 1}, {"mug", 4}, {"kettle", 7}}) {
        test::TempDir tmp;
        DemoOptions o;
        o.object = name;
        o.human_type = type;
        o.frames = 40;
        o.noise = false;
        o.variation = 0.0;
        generateDemonstration(o, tmp / "rec");
        const cv::Mat last = rgbd::RecordingReader(tmp / "rec").readFrame(39).color;
        const auto result = test::compareWithGolden(last, "synth", name + "_" + std::to_string(type) + "_final");
        EXPECT_TRUE(result.passed) << result.report;
    }
}

// The truth counts the hidden object surface a Kinect reads in the reference: in range, facing the
// ray within the grazing limit, with surface all round and no step in depth next to it, out of the
// projector's shadow. A plane through (0, 0, 0.7) m in C, turned by theta about the camera's y axis,
// meets the central ray at theta.
TEST(KinectModel, ReadableSurfaceFollowsTheGrazingLimitStepsAndShadow) {
    const rgbd::PinholeIntrinsics K;  // the Kinect default, 640 x 480
    auto plane = [&](double theta_deg) {
        const double t = theta_deg * M_PI / 180.0;
        const Eigen::Vector3d n(std::sin(t), 0, std::cos(t));
        cv::Mat depth(480, 640, CV_32FC1);
        for (int v = 0; v < 480; ++v)
            for (int u = 0; u < 640; ++u)
                depth.at<float>(v, u) = static_cast<float>(0.7 * n.z() / n.dot(K.backProject(u, v, 1.0)));
        return depth;
    };
    auto read = [&](const cv::Mat& depth, int u, int v, const KinectNoiseOptions& o) {
        return kinectReadable(depth, K, o).at<std::uint8_t>(v, u) == 1;
    };
    const KinectNoiseOptions o;  // grazing limit 78 degrees
    EXPECT_TRUE(read(plane(0), 320, 240, o));
    EXPECT_TRUE(read(plane(75), 320, 240, o));
    EXPECT_FALSE(read(plane(81), 320, 240, o));
    KinectNoiseOptions ideal;
    ideal.depth_noise = false;
    EXPECT_TRUE(read(plane(81), 320, 240, ideal)) << "a noise-free Kinect reads every surface in range";
    cv::Mat edge = plane(0);
    edge.at<float>(240, 321) = 0;
    EXPECT_FALSE(read(edge, 320, 240, o)) << "next to a pixel without surface";
    EXPECT_FALSE(read(plane(0), 0, 240, o)) << "on the image border";
    EXPECT_FALSE(read(cv::Mat(480, 640, CV_32FC1, cv::Scalar(0.45f)), 320, 240, o)) << "nearer than 0.5 m";
    EXPECT_FALSE(read(cv::Mat(480, 640, CV_32FC1, cv::Scalar(0.45f)), 320, 240, ideal)) << "nearer than 0.5 m";

    // A bar 0.6 m away in front of a wall at 0.7 m, from column 330 on: the wall's pixel next to the
    // bar is a mixed one, and the bar shadows the wall to its left by f b (1/0.6 - 1/0.7) pixels
    // (about 9.4 with the default f = 525 px and b = 7.5 cm).
    cv::Mat step(480, 640, CV_32FC1, cv::Scalar(0.7f));
    step(cv::Rect(330, 0, 310, 480)).setTo(0.6f);
    const double shadow_px = K.fx * o.baseline_m * (1 / 0.6 - 1 / 0.7);
    EXPECT_FALSE(read(step, 329, 240, o)) << "the pixel at the step";
    EXPECT_FALSE(read(step, 330, 240, o)) << "the bar's pixel at the step";
    EXPECT_TRUE(read(step, 331, 240, o)) << "the bar itself";
    EXPECT_FALSE(read(step, 330 - static_cast<int>(shadow_px) + 1, 240, o)) << "in the bar's shadow";
    EXPECT_TRUE(read(step, 330 - static_cast<int>(shadow_px) - 2, 240, o)) << "past the bar's shadow";
    EXPECT_TRUE(read(step, 329, 240, ideal)) << "a noise-free Kinect has neither";
}

TEST(SynthCli, SameSeedSameBytesAndTheRecordingValidates) {
    test::TempDir tmp;
    for (const char* out : {"a", "b"}) {
        const std::string cmd = std::string(GRASP_STUDIO_EXE) + " synth --object mug --grasp 4 --seed 1 --out " +
                                (tmp / out).string() + " > /dev/null 2>&1";
        ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    }
    EXPECT_NO_THROW(rgbd::validateRecording(tmp / "a"));
    ASSERT_TRUE(fs::exists(tmp / "a" / "truth.json"));
    size_t files = 0;
    for (const auto& entry : fs::recursive_directory_iterator(tmp / "a")) {
        if (!entry.is_regular_file()) continue;
        const fs::path other = tmp / "b" / fs::relative(entry.path(), tmp / "a");
        std::ifstream fa(entry.path(), std::ios::binary), fb(other, std::ios::binary);
        const std::string a((std::istreambuf_iterator<char>(fa)), {}), b((std::istreambuf_iterator<char>(fb)), {});
        ASSERT_EQ(a, b) << entry.path() << " differs between two runs with the same seed";
        ++files;
    }
    EXPECT_EQ(files, 2u * 90 + 2);
    // A type the paper did not demonstrate on the object is refused with exit 1.
    const std::string bad = std::string(GRASP_STUDIO_EXE) + " synth --object mug --grasp 7 --out " +
                            (tmp / "c").string() + " 2>/dev/null";
    EXPECT_EQ(WEXITSTATUS(std::system(bad.c_str())), 1);
    EXPECT_FALSE(fs::exists(tmp / "c"));
}
