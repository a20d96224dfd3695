// The object pose from the ArUco marker (engine/perception/object_pose) against independent truth:
// object-only scenes rendered here by the virtual Kinect (EGL) at turned poses, and the demo
// project's sixteen recordings when they are there, each against its truth.json X_WO. Also the
// "no result" cases (no marker, a marker no object carries), bad catalogue files, and the CLI.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/json_fields.h"
#include "perception/object_pose.h"
#include "rgbd/recording.h"
#include "support/cli_runner.h"
#include "support/egl_fixture.h"
#include "support/temp_dir.h"
#include "synth/demonstration.h"

namespace fs = std::filesystem;
using namespace grasp;
using namespace grasp::perception;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct PoseError {
    double position_m = 0;
    double yaw_deg = 0;
    double tilt_deg = 0;  // angle between the estimated and the true z_O
};

PoseError compare(const Eigen::Isometry3d& X_WO, const Eigen::Isometry3d& truth) {
    PoseError e;
    e.position_m = (X_WO.translation() - truth.translation()).norm();
    const Eigen::Vector3d x = X_WO.linear().col(0), xt = truth.linear().col(0);
    double d = std::atan2(x.y(), x.x()) - std::atan2(xt.y(), xt.x());
    d = std::remainder(d, 2 * kPi);
    e.yaw_deg = std::abs(d) * 180.0 / kPi;
    e.tilt_deg = std::acos(std::clamp(X_WO.linear().col(2).dot(truth.linear().col(2)), -1.0, 1.0)) * 180.0 / kPi;
    return e;
}

Eigen::Isometry3d truthPose(const fs::path& recording) {
    const fs::path file = recording / "truth.json";
    const nlohmann::json doc = readJsonFile(file);
    return JsonReader(doc, file.string()).pose("X_WO");
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

// Copies assets/objects' JSON files into `dir` and applies `edit` to the named object's document.
void copyCatalogue(const fs::path& dir, const std::string& object = "",
                   const std::function<void(nlohmann::json&)>& edit = {}) {
    fs::create_directories(dir);
    for (const auto& e : fs::directory_iterator(objectAssetsDir())) {
        if (e.path().extension() != ".json") continue;
        nlohmann::json doc = readJsonFile(e.path());
        if (e.path().stem() == object && edit) edit(doc);
        std::ofstream(dir / e.path().filename()) << doc.dump(2);
    }
}

// A recording of a bare table (a flat light-wood colour and the depth of the plane z_W = -0.12)
// seen from the head camera: no marker anywhere. Written without GL.
fs::path writeBareTable(const fs::path& out) {
    rgbd::RecordingInfo info;
    info.X_WC = synth::HeadCamera().X_WC();
    rgbd::RecordingWriter w(out, info);
    for (int i = 0; i < 3; ++i) {
        rgbd::RgbdFrame f;
        f.index = i;
        f.color = cv::Mat(480, 640, CV_8UC3, cv::Scalar(115, 163, 204));
        f.depth_mm = cv::Mat::zeros(480, 640, CV_16UC1);
        const Eigen::Vector3d o = info.X_WC.translation();
        for (int v = 0; v < 480; ++v)
            for (int u = 0; u < 640; ++u) {
                const Eigen::Vector3d ray_C = info.intrinsics.backProject(u, v, 1.0);
                const Eigen::Vector3d ray_W = info.X_WC.linear() * ray_C;
                if (ray_W.z() >= 0) continue;
                const double s = (-0.12 - o.z()) / ray_W.z();  // depth along z_C equals s for ray_C.z = 1
                f.depth_mm.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(s * 1000.0));
            }
        w.writeFrame(f);
    }
    return w.commit();
}

class ObjectPoseRendered : public test::EglTest {};

struct Scene {
    const char* object;
    Eigen::Vector3d pose;  // x, y (m), yaw (deg)
    std::uint64_t seed;
};

fs::path renderScene(const Scene& s, const fs::path& out) {
    synth::DemoOptions d;
    d.object = s.object;
    d.with_hand = false;
    d.object_pose = s.pose;
    d.seed = s.seed;
    d.frames = 5;
    synth::generateDemonstration(d, out);
    return out;
}

}  // namespace

TEST(ObjectPoseCatalogue, ReadsTheFiveObjectsFromTheAssets) {
    const auto catalogue = loadMarkerCatalogue();
    ASSERT_EQ(catalogue.size(), 5u);
    for (const auto& m : catalogue) {
        // The catalogue agrees with the virtual Kinect's own object models (what it renders).
        const synth::ObjectModel model = synth::makeObject(m.object);
        EXPECT_EQ(m.marker_id, model.marker.id) << m.object;
        EXPECT_DOUBLE_EQ(m.size_m, model.marker.size_m) << m.object;
        EXPECT_TRUE(m.X_OM.isApprox(model.marker.X_OM, 1e-9)) << m.object;
    }
}

TEST(ObjectPoseCatalogue, BadFieldsNameTheFileAndTheField) {
    struct Case {
        const char* field;
        std::function<void(nlohmann::json&)> edit;
    };
    const Case cases[] = {
        {"marker.size_m", [](nlohmann::json& j) { j["marker"]["size_m"] = -0.06; }},
        {"marker.id", [](nlohmann::json& j) { j["marker"]["id"] = 73; }},
        {"marker.dictionary", [](nlohmann::json& j) { j["marker"]["dictionary"] = "DICT_6X6_250"; }},
        {"marker.X_OM",
         [](nlohmann::json& j) {
             j["marker"]["X_OM"]["rotation"] = {1.0, 0.5, 0.0, 0.0};
         }},
        {"marker", [](nlohmann::json& j) { j.erase("marker"); }},
        {"marker.id", [](nlohmann::json& j) { j["marker"]["id"] = 1; }},  // the box's id
    };
    for (const Case& c : cases) {
        test::TempDir dir("catalogue");
        copyCatalogue(dir.path(), "mug", c.edit);
        try {
            loadMarkerCatalogue(dir.path());
            ADD_FAILURE() << "no error for a bad " << c.field;
        } catch (const InputError& e) {
            const std::string what = e.what();
            EXPECT_NE(what.find("mug.json"), std::string::npos) << what;
            EXPECT_NE(what.find(c.field), std::string::npos) << what;
        }
    }
    test::TempDir empty("catalogue");
    EXPECT_THROW(loadMarkerCatalogue(empty.path()), InputError);
    EXPECT_THROW(loadMarkerCatalogue(empty.path() / "missing"), InputError);
}

TEST(ObjectPoseNoResult, ABareTableGivesNoPoseWithAReason) {
    test::TempDir dir("objpose");
    const fs::path rec = writeBareTable(dir.path() / "bare");
    const auto none = findObjectPose(rec, {});
    EXPECT_FALSE(none.has_value());
    EXPECT_NE(none.reason().find("no marker"), std::string::npos) << none.reason();
    EXPECT_NE(none.reason().find("frames 0..2"), std::string::npos) << none.reason();
    // The CLI: exit 3 with the reason.
    const auto r = test::runCli("object-pose " + rec.string());
    EXPECT_EQ(r.exit_code, 3) << r.output;
    EXPECT_NE(r.output.find("no marker"), std::string::npos) << r.output;
    // Bad requests are input errors.
    ObjectPoseOptions bad;
    bad.first_frame = 3;
    EXPECT_THROW(findObjectPose(rec, bad), InputError);
    bad.first_frame = 0;
    bad.object = "teapot";
    EXPECT_THROW(findObjectPose(rec, bad), InputError);
}

TEST_F(ObjectPoseRendered, TurnedObjectsAgreeWithTheirTruth) {
    const Scene scenes[] = {
        {"mug", {0.34, -0.08, -35.0}, 31},
        {"box", {0.42, 0.10, 30.0}, 32},
        {"kettle", {0.38, 0.06, -60.0}, 33},
        {"dish", {0.40, -0.06, 50.0}, 34},
    };
    for (const Scene& s : scenes) {
        test::TempDir dir("objpose");
        const fs::path rec = renderScene(s, dir.path() / "scene");
        const Eigen::Isometry3d truth = truthPose(rec);
        const auto pose = findObjectPose(rec, {});
        ASSERT_TRUE(pose) << s.object << ": " << pose.reason();
        EXPECT_EQ(pose->object, s.object);
        EXPECT_EQ(pose->frames_used, 5) << s.object;
        const PoseError e = compare(pose->X_WO, truth);
        std::printf(
            "%-6s at yaw %+5.1f: position %.2f mm, yaw %.3f deg, tilt %.3f deg, reprojection %.3f px, "
            "depth %d points (%.2f mm RMS, moved %.2f mm), marker tilt %.2f deg\n",
            s.object, s.pose.z(), e.position_m * 1000, e.yaw_deg, e.tilt_deg, pose->reprojection_px, pose->depth_points,
            pose->depth_residual_mm, pose->depth_correction_m * 1000, pose->tilt_deg);
        EXPECT_LE(e.position_m, 0.005) << s.object;
        EXPECT_LE(e.yaw_deg, 1.0) << s.object;
        EXPECT_LE(e.tilt_deg, 1.0) << s.object;
        EXPECT_TRUE(pose->upright) << s.object;
        EXPECT_NEAR(pose->yaw_deg, s.pose.z(), 1.0) << s.object;
        EXPECT_LT(pose->reprojection_px, 1.0) << s.object;

        // The JSON carries the pose as poseToJson writes it, and reads back.
        const nlohmann::json j = objectPoseToJson(*pose);
        const Eigen::Isometry3d back = JsonReader(j, "object_pose").pose("X_WO");
        EXPECT_TRUE(back.isApprox(pose->X_WO, 1e-9));
        EXPECT_EQ(j.at("format"), "grasp-studio-object-pose");
    }
}

TEST_F(ObjectPoseRendered, AMarkerNoObjectCarriesIsNoResultAndTheCliPrintsThePose) {
    test::TempDir dir("objpose");
    const fs::path rec = renderScene({"mug", {0.36, 0.05, 20.0}, 41}, dir.path() / "scene");
    // A catalogue without the mug: its marker (id 4) is seen but belongs to no object.
    const fs::path objects = dir.path() / "objects";
    copyCatalogue(objects);
    fs::remove(objects / "mug.json");
    ObjectPoseOptions options;
    options.objects_dir = objects;
    const auto none = findObjectPose(rec, options);
    EXPECT_FALSE(none.has_value());
    EXPECT_NE(none.reason().find("saw only id 4"), std::string::npos) << none.reason();

    const auto r = test::runCli("object-pose " + rec.string() + " --frames 3");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json j = nlohmann::json::parse(r.output);
    EXPECT_EQ(j.at("object"), "mug");
    EXPECT_EQ(j.at("frames_used"), 3);
    const PoseError e = compare(JsonReader(j, "stdout").pose("X_WO"), truthPose(rec));
    EXPECT_LE(e.position_m, 0.005);
    EXPECT_LE(e.yaw_deg, 1.0);
}

TEST(ObjectPoseDemo, TheSixteenDemoRecordingsAgreeWithTheirTruth) {
    const fs::path dir = fs::path(GRASP_SOURCE_DIR) / "projects/demo/recordings";
    if (!fs::exists(dir / "mug_moved" / "truth.json"))
        GTEST_SKIP() << "no rendered demo recordings in " << dir << " (run grasp-studio prepare projects/demo)";
    std::vector<fs::path> recordings;
    for (const auto& e : fs::directory_iterator(dir))
        if (fs::exists(e.path() / "truth.json")) recordings.push_back(e.path());
    std::sort(recordings.begin(), recordings.end());
    EXPECT_EQ(recordings.size(), 16u);

    // Each refinement on and off, to show what it buys (the default is the last).
    struct Variant {
        const char* name;
        bool depth;
        double upright_deg;
    };
    const Variant variants[] = {{"PnP only", false, 0.0},
                                {"PnP + upright", false, 8.0},
                                {"PnP + depth", true, 0.0},
                                {"PnP + depth + upright", true, 8.0}};
    for (const Variant& v : variants) {
        std::vector<double> pos, yaw, tilt;
        for (const fs::path& rec : recordings) {
            ObjectPoseOptions options;
            options.use_depth = v.depth;
            options.upright_tolerance_deg = v.upright_deg;
            const auto pose = findObjectPose(rec, options);
            ASSERT_TRUE(pose) << rec << ": " << pose.reason();
            const std::string object = readJsonFile(rec / "truth.json").at("object").get<std::string>();
            EXPECT_EQ(pose->object, object) << rec;
            const PoseError e = compare(pose->X_WO, truthPose(rec));
            pos.push_back(e.position_m * 1000);
            yaw.push_back(e.yaw_deg);
            tilt.push_back(e.tilt_deg);
            const bool is_default = v.depth && v.upright_deg > 0;
            if (is_default) {
                std::printf(
                    "  %-13s position %.2f mm, yaw %.3f deg, tilt %.3f deg, reprojection %.3f px, "
                    "depth RMS %.2f mm\n",
                    rec.filename().c_str(), e.position_m * 1000, e.yaw_deg, e.tilt_deg, pose->reprojection_px,
                    pose->depth_residual_mm);
                EXPECT_LE(e.position_m, 0.005) << rec;
                EXPECT_LE(e.yaw_deg, 1.0) << rec;
                EXPECT_LE(e.tilt_deg, 1.0) << rec;
            }
        }
        std::printf(
            "%-22s over %zu: position max %.2f median %.2f mm; yaw max %.3f median %.3f deg; "
            "tilt max %.3f median %.3f deg\n",
            v.name, pos.size(), *std::max_element(pos.begin(), pos.end()), median(pos),
            *std::max_element(yaw.begin(), yaw.end()), median(yaw), *std::max_element(tilt.begin(), tilt.end()),
            median(tilt));
    }
}
