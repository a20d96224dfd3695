// The camera's pose from a calibration board (engine/perception/camera_calibration) against the
// virtual Kinect's own X_WC: scenes rendered here (EGL) with the board of assets/boards lying on the
// table, seen from HIRO's neck at several poses, with Kinect noise; also the CLI that writes the pose
// into recording.json (after which observe places the scene), and its refusals.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/json_fields.h"
#include "perception/camera_calibration.h"
#include "rgbd/recording.h"
#include "support/cli_runner.h"
#include "support/egl_fixture.h"
#include "support/temp_dir.h"
#include "synth/demonstration.h"

namespace fs = std::filesystem;
using namespace grasp;
using namespace grasp::perception;

namespace {

const fs::path kBoard = fs::path(GRASP_SOURCE_DIR) / "assets" / "boards" / "hiro_table.json";

std::vector<synth::MarkerSpec> drawnBoard(const CalibrationBoard& board) {
    std::vector<synth::MarkerSpec> markers;
    for (const BoardMarker& m : board.markers) markers.push_back({m.id, m.size_m, m.X_WM});
    return markers;
}

double angleDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
    return Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle() * 180.0 / M_PI;
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

class CameraCalibrationRendered : public test::EglTest {};

}  // namespace

TEST_F(CameraCalibrationRendered, RecoversTheCameraPoseWithin5mmAndAThirdOfADegree) {
    const CalibrationBoard board = loadCalibrationBoard(kBoard);
    struct Case {
        const char* object;
        Eigen::Vector3d object_pose;
        double yaw, pitch;
    };
    const Case cases[] = {{"mug", {0.36, 0.00, 0}, 0.0, 1.20},       {"box", {0.45, 0.10, 30}, 0.20, 1.10},
                          {"dish", {0.36, -0.08, -20}, -0.25, 1.05}, {"bottle", {0.50, 0.05, 0}, 0.0, 0.95},
                          {"kettle", {0.40, -0.05, 45}, 0.10, 1.22}, {"box", {0.32, -0.12, 10}, -0.10, 1.15}};
    test::TempDir tmp;
    int seed = 300;
    for (const Case& c : cases) {
        synth::DemoOptions o;
        o.object = c.object;
        o.with_hand = false;
        o.frames = 6;
        o.seed = ++seed;
        o.object_pose = c.object_pose;
        o.camera.head_yaw_rad = c.yaw;
        o.camera.head_pitch_rad = c.pitch;
        o.board = drawnBoard(board);
        const fs::path rec = tmp / ("scene_" + std::to_string(seed));
        synth::generateDemonstration(o, rec);
        const rgbd::RecordingReader reader(rec);
        const Eigen::Isometry3d truth = o.camera.X_WC();
        const CameraCalibration got = calibrateCamera(reader, board);
        CalibrationOptions corners_only;
        corners_only.depth_refinement = false;
        const CameraCalibration pnp = calibrateCamera(reader, board, corners_only);
        const double position_mm = 1000.0 * (got.X_WC.translation() - truth.translation()).norm();
        const double angle_deg = angleDeg(got.X_WC, truth);
        std::printf(
            "  %-6s neck (%.2f, %.2f): %zu markers, %.2f mm %.3f deg (corners alone %.2f mm %.3f deg), "
            "corners %.2f px, %d depth points %.2f mm RMS\n",
            c.object, c.yaw, c.pitch, got.markers_used.size(), position_mm, angle_deg,
            1000.0 * (pnp.X_WC.translation() - truth.translation()).norm(), angleDeg(pnp.X_WC, truth),
            got.reprojection_px, got.depth_points, got.plane_rms_mm);
        SCOPED_TRACE(rec.filename().string());
        EXPECT_GE(got.markers_used.size(), 2u) << "the board lies in view";
        EXPECT_LE(position_mm, 5.0);
        EXPECT_LE(angle_deg, 0.3);
        EXPECT_GT(got.depth_points, 1000);
        EXPECT_LT(got.reprojection_px, 1.0);
    }
}

TEST_F(CameraCalibrationRendered, TheCliWritesThePoseThatObserveThenUses) {
    test::TempDir tmp;
    const fs::path rec = tmp / "demo";
    const auto synth = test::runCli("synth --object box --grasp 7 --seed 9 --frames 40 --board " + quoted(kBoard) +
                                    " --out " + quoted(rec));
    ASSERT_EQ(synth.exit_code, 0) << synth.output;
    const Eigen::Isometry3d truth = rgbd::RecordingReader(rec).info().X_WC;
    // As a sensor writes it: the camera's pose not known, so observe refuses it and says how to give it.
    nlohmann::json info = readJsonFile(rec / "recording.json");
    info["X_WC"] = nullptr;
    writeJsonFileAtomic(rec / "recording.json", info);
    const auto refused = test::runCli("observe " + quoted(rec));
    EXPECT_EQ(refused.exit_code, 1) << refused.output;
    EXPECT_NE(refused.output.find("grasp-studio calibrate"), std::string::npos) << refused.output;

    const auto calibrated = test::runCli("calibrate " + quoted(rec) + " --board " + quoted(kBoard));
    ASSERT_EQ(calibrated.exit_code, 0) << calibrated.output;
    EXPECT_NE(calibrated.output.find(" of 6 seen in 10 frames"), std::string::npos) << calibrated.output;
    const rgbd::RecordingReader after(rec);
    ASSERT_TRUE(after.info().camera_pose_known);
    EXPECT_LE((after.info().X_WC.translation() - truth.translation()).norm(), 0.005);
    EXPECT_LE(angleDeg(after.info().X_WC, truth), 0.3);
    const nlohmann::json account = readJsonFile(rec / "calibration.json");
    EXPECT_EQ(account.at("format"), "grasp-studio-calibration");
    EXPECT_TRUE(account.at("depth").at("refined").get<bool>());
    EXPECT_EQ(after.info().fps, 30.0) << "every other field of recording.json is kept";
    const auto observed = test::runCli("observe " + quoted(rec));
    EXPECT_EQ(observed.exit_code, 0) << observed.output;
}

TEST_F(CameraCalibrationRendered, ABoardNotInViewOrABadBoardFileIsOneLineAndChangesNothing) {
    test::TempDir tmp;
    const fs::path rec = tmp / "scene";
    synth::DemoOptions o;
    o.with_hand = false;
    o.frames = 3;
    synth::generateDemonstration(o, rec);  // no board in the scene: only the mug's marker (id 4)
    const std::string before = readJsonFile(rec / "recording.json").dump();
    const auto unseen = test::runCli("calibrate " + quoted(rec) + " --board " + quoted(kBoard));
    EXPECT_EQ(unseen.exit_code, 1) << unseen.output;
    EXPECT_NE(unseen.output.find("no marker of the board 'hiro_table' (DICT_4X4_50 id 10, 11, 12, 13, 14, 15)"),
              std::string::npos)
        << unseen.output;
    EXPECT_NE(unseen.output.find("saw id 4, not on the board"), std::string::npos) << unseen.output;

    nlohmann::json bad = readJsonFile(kBoard);
    bad["markers"][1]["id"] = 10;
    writeJsonFileAtomic(tmp / "twice.json", bad);
    const auto twice = test::runCli("calibrate " + quoted(rec) + " --board " + quoted(tmp / "twice.json"));
    EXPECT_EQ(twice.exit_code, 1);
    EXPECT_NE(twice.output.find("markers[1].id"), std::string::npos) << twice.output;
    bad = readJsonFile(kBoard);
    bad["markers"][0]["size_m"] = -0.08;
    writeJsonFileAtomic(tmp / "negative.json", bad);
    const auto negative = test::runCli("calibrate " + quoted(rec) + " --board " + quoted(tmp / "negative.json"));
    EXPECT_EQ(negative.exit_code, 1);
    EXPECT_NE(negative.output.find("markers[0].size_m"), std::string::npos) << negative.output;
    EXPECT_EQ(readJsonFile(rec / "recording.json").dump(), before) << "a failed calibration changes nothing";
    EXPECT_FALSE(fs::exists(rec / "calibration.json"));
}
