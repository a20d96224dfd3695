// The real ROS path: a roscore on a loopback port, `grasp-studio publish` playing a recording as the
// openni_launch topics, and the ros source (in this process, and `grasp-studio record` as its own
// process) capturing it. Every frame arrives with its colour and depth bit for bit, the intrinsics as
// published, and observing the captured demonstration gives what observing the original gives.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <future>
#include <iterator>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "capture/frame_source.h"
#include "capture/record.h"
#include "support/cli_runner.h"
#include "support/random_recording.h"
#include "support/roscore.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;
using namespace grasp;

namespace {

bool onPath(const std::string& program) {
    return std::system(("command -v " + program + " >/dev/null 2>&1").c_str()) == 0;
}

nlohmann::json readJson(const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

// Where two JSON documents differ (numbers within 1e-9, as the camera pose's round trip through a
// rotation matrix may move the last bits); empty when they agree.
std::string jsonDifference(const nlohmann::json& a, const nlohmann::json& b, const std::string& at = "") {
    if (a.is_number() && b.is_number())
        return std::abs(a.get<double>() - b.get<double>()) <= 1e-9 * std::max(1.0, std::abs(a.get<double>()))
                   ? ""
                   : at + ": " + a.dump() + " vs " + b.dump();
    if (a.type() != b.type() || a.size() != b.size()) return at + ": " + a.dump() + " vs " + b.dump();
    if (a.is_object()) {
        for (auto it = a.begin(); it != a.end(); ++it) {
            if (!b.contains(it.key())) return at + "." + it.key() + " is missing";
            if (std::string d = jsonDifference(it.value(), b.at(it.key()), at + "." + it.key()); !d.empty()) return d;
        }
        return "";
    }
    if (a.is_array()) {
        for (size_t i = 0; i < a.size(); ++i)
            if (std::string d = jsonDifference(a[i], b[i], at + "[" + std::to_string(i) + "]"); !d.empty()) return d;
        return "";
    }
    return a == b ? "" : at + ": " + a.dump() + " vs " + b.dump();
}

// One roscore for the suite (ros::init runs once per process).
class RosCapture : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        if (!onPath("roscore")) {
            skip_ = "roscore is not installed (Debian: apt-get install ros-core); the ros source is not tested";
            return;
        }
        roscore_ = new test::Roscore;
        error_ = roscore_->start();
    }
    static void TearDownTestSuite() {
        delete roscore_;
        roscore_ = nullptr;
    }
    void SetUp() override {
        if (!skip_.empty()) GTEST_SKIP() << skip_;
        ASSERT_TRUE(error_.empty()) << error_;
    }
    // `grasp-studio publish REC` in the background, waiting for our subscribers first.
    static std::future<test::CliResult> publishInBackground(const fs::path& recording) {
        return std::async(std::launch::async, [recording] {
            return test::runCli("publish " + quoted(recording) + " --wait-for-subscribers 30");
        });
    }
    static test::Roscore* roscore_;
    static std::string skip_, error_;
};
test::Roscore* RosCapture::roscore_ = nullptr;
std::string RosCapture::skip_, RosCapture::error_;

}  // namespace

TEST_F(RosCapture, EveryPublishedFrameArrivesBitForBit) {
    test::TempDir tmp;
    const rgbd::RecordingReader original(test::writeRandomRecording(tmp / "original", 30, 160, 120));
    auto publisher = publishInBackground(original.path());
    capture::RosSourceOptions options;
    options.first_message_timeout_s = 30;
    const auto source = capture::openRosSource(options);
    capture::RecordOptions record;
    record.max_frames = 30;
    const capture::RecordReport report = capture::recordFromSource(*source, tmp / "captured", record);
    const test::CliResult published = publisher.get();
    ASSERT_EQ(published.exit_code, 0) << published.output;
    EXPECT_NE(published.output.find("30 frames published"), std::string::npos) << published.output;

    EXPECT_EQ(report.frames, 30);
    EXPECT_EQ(report.stats.dropped, 0);
    EXPECT_EQ(report.stats.unpaired, 0);
    const rgbd::RecordingReader captured(tmp / "captured");
    ASSERT_EQ(captured.frameCount(), 30);
    for (int i = 0; i < 30; ++i) {
        const rgbd::RgbdFrame a = original.readFrame(i), b = captured.readFrame(i);
        EXPECT_EQ(cv::norm(a.color, b.color, cv::NORM_INF), 0.0) << "colour of frame " << i;
        EXPECT_EQ(cv::norm(a.depth_mm, b.depth_mm, cv::NORM_INF), 0.0) << "depth of frame " << i;
    }
    const rgbd::PinholeIntrinsics &k = captured.info().intrinsics, &truth = original.info().intrinsics;
    EXPECT_EQ(k.width, truth.width);
    EXPECT_EQ(k.height, truth.height);
    EXPECT_DOUBLE_EQ(k.fx, truth.fx);
    EXPECT_DOUBLE_EQ(k.fy, truth.fy);
    EXPECT_DOUBLE_EQ(k.cx, truth.cx);
    EXPECT_DOUBLE_EQ(k.cy, truth.cy);
    EXPECT_NEAR(report.source_seconds, 29 / 30.0, 1e-6) << "the stamps carry the recording's clock";
    EXPECT_FALSE(captured.info().camera_pose_known) << "a camera topic does not say where the camera is";
}

// The same document without the recordings' paths (at any depth): two projects name their own.
void eraseRecordingPaths(nlohmann::json& doc) {
    if (doc.is_object()) {
        doc.erase("recording");
        for (auto& [key, value] : doc.items()) eraseRecordingPaths(value);
    } else if (doc.is_array()) {
        for (auto& value : doc) eraseRecordingPaths(value);
    }
}

// A project of one demonstration and a scene of its object moved, for teach; `demonstration` is
// copied in, so that teach reads the same scene beside either version of it.
fs::path teachProject(const fs::path& folder, const fs::path& demonstration, const fs::path& scene,
                      const fs::path& database) {
    fs::create_directories(folder / "recordings");
    fs::copy(demonstration, folder / "recordings" / "box_7", fs::copy_options::recursive);
    fs::copy(scene, folder / "recordings" / "box_moved", fs::copy_options::recursive);
    fs::copy_file(database, folder / "hands.sqlite");
    const nlohmann::json doc = {{"format", "grasp-studio-project"},
                                {"version", 1},
                                {"name", folder.filename().string()},
                                {"database", "hands.sqlite"},
                                {"recordings",
                                 {{{"name", "box_7"}, {"path", "recordings/box_7"}, {"generator", nullptr}},
                                  {{"name", "box_moved"}, {"path", "recordings/box_moved"}, {"generator", nullptr}}}}};
    std::ofstream(folder / "project.json") << doc.dump(2);
    return folder;
}

// `grasp-studio record --source ros` in its own process captures a demonstration that `publish`
// plays with HIRO's neck on /joint_states: the camera pose comes from the neck, and observe and teach
// give on the capture what they give on the original.
TEST_F(RosCapture, RecordCommandCapturesADemonstrationThatObservesAndTeachesTheSame) {
    test::TempDir tmp;
    const fs::path demo = tmp / "demo";
    const test::CliResult synth = test::runCli("synth --object box --grasp 7 --seed 5 --frames 40 --out " +
                                               quoted(demo));
    ASSERT_EQ(synth.exit_code, 0) << synth.output;

    auto recorder = std::async(std::launch::async, [&] {
        return test::runCli("record --source ros --frames 40 --out " + quoted(tmp / "captured"));
    });
    const test::CliResult published = test::runCli("publish " + quoted(demo) + " --wait-for-subscribers 30");
    const test::CliResult recorded = recorder.get();
    ASSERT_EQ(published.exit_code, 0) << published.output;
    ASSERT_EQ(recorded.exit_code, 0) << recorded.output;
    EXPECT_NE(published.output.find("HEAD_JOINT1 1.2000 rad on /joint_states"), std::string::npos)
        << "the virtual Kinect's neck pitch: " << published.output;
    EXPECT_NE(recorded.output.find("40 frames"), std::string::npos) << recorded.output;
    EXPECT_NE(recorded.output.find("0 dropped, 0 unpaired"), std::string::npos) << recorded.output;
    EXPECT_NE(recorded.output.find("X_WC from /joint_states"), std::string::npos) << recorded.output;
    EXPECT_NE(recorded.output.find("note: only the first 10 frames (0.33 s) are still (frame 10: "), std::string::npos)
        << "the demonstration's hand enters after 10 frames: " << recorded.output;
    const Eigen::Isometry3d rendered = rgbd::RecordingReader(demo).info().X_WC,
                            captured = rgbd::RecordingReader(tmp / "captured").info().X_WC;
    EXPECT_LT((captured.matrix() - rendered.matrix()).cwiseAbs().maxCoeff(), 1e-9)
        << "the camera pose through HIRO's neck and the mount is the one the demonstration was rendered from";

    for (const fs::path& rec : {demo, tmp / "captured"}) {
        const test::CliResult observed = test::runCli("observe " + quoted(rec));
        ASSERT_EQ(observed.exit_code, 0) << rec << ": " << observed.output;
    }
    nlohmann::json a = readJson(demo / "observation.json"), b = readJson(tmp / "captured" / "observation.json");
    a.erase("recording");
    b.erase("recording");
    EXPECT_EQ(jsonDifference(a, b), "") << "the observation of the captured recording differs from the original's";

    // teach on each, beside the same scene of the box moved, with the same small database.
    const fs::path scene = tmp / "box_moved", db = tmp / "hands.sqlite";
    ASSERT_EQ(test::runCli("synth --object box --no-hand --frames 6 --object-pose 0.40,0.10,20 --out " + quoted(scene))
                  .exit_code,
              0);
    ASSERT_EQ(test::runCli("db init " + quoted(db)).exit_code, 0);
    const test::CliResult seeded = test::runCli("db seed " + quoted(db) + " --per-type 4");
    ASSERT_EQ(seeded.exit_code, 0) << seeded.output;
    for (const char* version : {"original", "captured"}) {
        const fs::path project = teachProject(tmp / ("teach_" + std::string(version)),
                                              std::string(version) == "original" ? demo : tmp / "captured", scene, db);
        const test::CliResult taught = test::runCli("teach " + quoted(project) + " --out " + quoted(project / "out"));
        ASSERT_EQ(taught.exit_code, 0) << version << ": " << taught.output;
    }
    for (const char* file : {"observation.json", "grasp.json", "plan.json", "sim.json"}) {
        nlohmann::json x = readJson(tmp / "teach_original" / "out" / "box_7" / file),
                       y = readJson(tmp / "teach_captured" / "out" / "box_7" / file);
        for (nlohmann::json* doc : {&x, &y}) eraseRecordingPaths(*doc);
        EXPECT_EQ(jsonDifference(x, y), "") << file << " of teach differs between the original and the capture";
    }
}
