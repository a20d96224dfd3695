// The headless studio: golden screenshots of the whole window and of the 3D view, the timeline's
// keyboard shortcuts, scripted sessions, and the review of a mapped and planned grasp.
#include <algorithm>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "app/observation_session.h"
#include "core/errors.h"
#include "core/json_fields.h"
#include "headless/headless_script.h"
#include "headless/headless_studio.h"
#include "db/database.h"
#include "perception/camera_calibration.h"
#include "pipeline/seed_database.h"
#include "project/project.h"
#include "rgbd/recording.h"
#include "robot/gripper.h"
#include "studio_ui.h"
#include "support/golden_image.h"
#include "support/random_recording.h"
#include "support/temp_dir.h"
#include "synth/demonstration.h"
#include "synth/tabletop_demo.h"

namespace fs = std::filesystem;
using namespace grasp;
using namespace grasp::studio;

namespace {

// One headless studio for the suite: EGL and ImGui set up once, with the demo recording rendered
// into a temporary folder named "tabletop" (the name the info panel shows).
class HeadlessStudioTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        try {
            studio_ = new HeadlessStudio(HeadlessOptions{960, 600, 1.0 / 30.0});
        } catch (const UnavailableError& e) {
            skip_reason_ = e.what();
            return;
        }
        tmp_ = new test::TempDir("grasp-headless");
        synth::renderTabletopDemo(*tmp_ / "tabletop");
    }
    static void TearDownTestSuite() {
        delete studio_;
        delete tmp_;
        studio_ = nullptr;
        tmp_ = nullptr;
    }
    // Mapped as the demonstrated type 7 and planned, as the Mapping and Dispatch tabs do.
    static void planAsType7(Document& doc) {
        doc.grasp.setHumanTypeOverride(7);
        doc.grasp.mapObservation();
        doc.grasp.planMapped(robot::ArmChoice::Auto);
        ASSERT_TRUE(doc.grasp.plan()) << doc.grasp.planReason();
    }
    void SetUp() override {
        if (!studio_) GTEST_SKIP() << "no EGL device here: " << skip_reason_;
        studio_->document().openRecording((*tmp_ / "tabletop").string());
        studio_->renderFrames(3);
    }
    static HeadlessStudio* studio_;
    static test::TempDir* tmp_;
    static std::string skip_reason_;
};
HeadlessStudio* HeadlessStudioTest::studio_ = nullptr;
test::TempDir* HeadlessStudioTest::tmp_ = nullptr;
std::string HeadlessStudioTest::skip_reason_;

}  // namespace

TEST_F(HeadlessStudioTest, WindowAndViewMatchTheirGoldens) {
    Document& doc = studio_->document();
    doc.playback.goToFrame(20);
    doc.camera.target_W = Eigen::Vector3d(0.45, 0.0, -0.08);
    doc.camera.distance_m = 1.2;
    doc.camera.yaw_deg = 215.0;
    doc.camera.pitch_deg = 40.0;
    studio_->renderFrames(3);

    const cv::Mat window = studio_->screenshotWindow();
    ASSERT_EQ(window.cols, 960);
    ASSERT_EQ(window.rows, 600);
    const auto window_result = test::compareWithGolden(window, "studio", "window_tabletop_frame20");
    EXPECT_TRUE(window_result.passed) << window_result.report;

    const cv::Mat view = studio_->screenshotView();
    const PanelRect r = studio_->ui().layoutOf("3d");
    EXPECT_NEAR(view.cols, r.w, 8);  // the view fills its panel, less the padding
    const auto view_result = test::compareWithGolden(view, "studio", "view_tabletop_frame20");
    EXPECT_TRUE(view_result.passed) << view_result.report;
}

TEST_F(HeadlessStudioTest, TimelineKeys) {
    Document& doc = studio_->document();
    ASSERT_EQ(doc.playback.frameIndex(), 0);
    studio_->pressKey("right");
    studio_->pressKey("right");
    EXPECT_EQ(doc.playback.frameIndex(), 2);
    studio_->pressKey("left");
    EXPECT_EQ(doc.playback.frameIndex(), 1);
    studio_->pressKey("end");
    EXPECT_EQ(doc.playback.frameIndex(), doc.playback.frameCount() - 1);
    studio_->pressKey("right");
    EXPECT_EQ(doc.playback.frameIndex(), doc.playback.frameCount() - 1)
        << "stepping past the end stays on the last frame";
    studio_->pressKey("home");
    EXPECT_EQ(doc.playback.frameIndex(), 0);
    EXPECT_THROW(studio_->pressKey("f13"), InputError);
}

// F1 opens the shortcut overlay over the window and F1 or Esc closes it (golden help_overlay).
TEST_F(HeadlessStudioTest, F1ShowsTheShortcutsAndEscClosesThem) {
    Document& doc = studio_->document();
    ASSERT_FALSE(doc.show_help);
    studio_->pressKey("f1");
    EXPECT_TRUE(doc.show_help);
    doc.log.clear();
    studio_->renderFrames(2);
    const auto shot = test::compareWithGolden(studio_->screenshotWindow(), "studio", "help_overlay");
    EXPECT_TRUE(shot.passed) << shot.report;
    studio_->pressKey("escape");
    EXPECT_FALSE(doc.show_help);
    studio_->pressKey("f1");
    studio_->pressKey("f1");
    EXPECT_FALSE(doc.show_help) << "F1 toggles";
}

TEST_F(HeadlessStudioTest, SpacePlaysAtTheRecordingsFrameRate) {
    Document& doc = studio_->document();
    studio_->pressKey("space");  // two UI frames of 1/30 s each: the press and the release
    ASSERT_TRUE(doc.playback.playing());
    const int start = doc.playback.frameIndex();
    studio_->renderFrames(10);  // 10 more frames of 1/30 s at 30 fps
    EXPECT_EQ(doc.playback.frameIndex() - start, 10);
    studio_->pressKey("space");
    EXPECT_FALSE(doc.playback.playing());
    const int paused_at = doc.playback.frameIndex();
    studio_->renderFrames(5);
    EXPECT_EQ(doc.playback.frameIndex(), paused_at);
    // Playing to the end stops there.
    studio_->pressKey("space");
    studio_->renderFrames(100);
    EXPECT_FALSE(doc.playback.playing());
    EXPECT_EQ(doc.playback.frameIndex(), doc.playback.frameCount() - 1);
}

TEST_F(HeadlessStudioTest, ABadFrameIsLoggedNotFatal) {
    test::TempDir tmp;
    fs::copy(*tmp_ / "tabletop", tmp / "broken", fs::copy_options::recursive);
    std::ofstream(tmp / "broken" / "depth" / "000003.png", std::ios::trunc) << "garbage";
    Document& doc = studio_->document();
    doc.openRecording((tmp / "broken").string());
    studio_->pressKey("right");
    studio_->pressKey("right");
    studio_->pressKey("right");  // frame 3 is unreadable
    EXPECT_EQ(doc.playback.frameIndex(), 2);
    ASSERT_FALSE(doc.log.lines().empty());
    EXPECT_EQ(doc.log.lines().back().level, LogLevel::Error);
    EXPECT_NE(doc.log.lines().back().text.find("000003.png: not a PNG"), std::string::npos);
}

TEST(HeadlessScript, WritesTheScreenshotsItAsksFor) {
    test::TempDir tmp;
    {
        // A context only to render the recording the script opens.
        HeadlessStudio studio(HeadlessOptions{320, 240, 0.05});
        synth::renderTabletopDemo(tmp / "rec", synth::TabletopDemoOptions{8, 30.0, 2});
    }
    std::ofstream(tmp / "script.json") << R"({
      "format": "grasp-studio-script", "version": 1,
      "window": {"width": 640, "height": 400},
      "actions": [
        {"do": "open_recording", "path": "rec"},
        {"do": "go_to_frame", "frame": 7},
        {"do": "select_panel", "panel": "log"},
        {"do": "set_orbit_camera", "distance": 1.0, "yaw_deg": 180, "pitch_deg": 60},
        {"do": "screenshot", "path": "shots/window.png"},
        {"do": "screenshot", "path": "shots/view.png", "region": "3d_view"}
      ]})";
    const auto result = runHeadlessScript(tmp / "script.json", tmp / "out");
    ASSERT_EQ(result.screenshots.size(), 2u);
    const cv::Mat window = cv::imread((tmp / "out/shots/window.png").string());
    const cv::Mat view = cv::imread((tmp / "out/shots/view.png").string());
    EXPECT_EQ(window.cols, 640);
    EXPECT_EQ(window.rows, 400);
    EXPECT_LT(view.cols, 640);
    EXPECT_GT(view.cols, 200);
}

TEST(HeadlessScript, BadActionsNameTheirIndexAndField) {
    test::TempDir tmp;
    std::ofstream(tmp / "script.json") << R"({"format": "grasp-studio-script", "version": 1,
      "actions": [{"do": "wait_frames", "frames": 1}, {"do": "fly_to_moon"}]})";
    try {
        runHeadlessScript(tmp / "script.json", tmp / "out");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("field 'actions[1].do' 'fly_to_moon' is not an action"), std::string::npos)
            << e.what();
    }
    std::ofstream(tmp / "script2.json") << R"({"format": "grasp-studio-script", "version": 1,
      "actions": [{"do": "open_recording", "path": "nowhere"}]})";
    try {
        runHeadlessScript(tmp / "script2.json", tmp / "out");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("actions[0] (open_recording)"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("not a recording folder"), std::string::npos) << e.what();
    }
    // A calibration that finds no board fails its action, as the Record tab's Calibrate logs it.
    test::writeRandomRecording(tmp / "rec", 3, 160, 120);
    std::ofstream(tmp / "script3.json") << R"({"format": "grasp-studio-script", "version": 1,
      "actions": [{"do": "open_recording", "path": "rec"}, {"do": "calibrate", "board": "boards/hiro_table.json"}]})";
    try {
        runHeadlessScript(tmp / "script3.json", tmp / "out");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("actions[1] (calibrate)"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("no marker of the board 'hiro_table'"), std::string::npos) << e.what();
    }
}

TEST(GeneratePanel, RendersADemonstrationIntoTheProjectAndOpensIt) {
    test::TempDir tmp;
    std::ofstream(tmp / "project.json") << R"({"format": "grasp-studio-project", "version": 1, "name": "gen",
        "custom_field": "kept", "recordings": []})";
    HeadlessStudio studio(HeadlessOptions{640, 400, 0.05});
    Document& doc = studio.document();
    doc.openProject(tmp.path());
    const nlohmann::json generator = {
        {"kind", "virtual-kinect"}, {"object", "bottle"}, {"grasp", 1}, {"seed", 3}, {"frames", 40}, {"noise", false}};
    doc.startGeneration("bottle_1", generator);
    ASSERT_TRUE(doc.generating());
    studio.renderFrames(5);  // one rendered demonstration frame per UI frame
    EXPECT_EQ(doc.generationProgress(), std::make_pair(5, 40));
    EXPECT_FALSE(fs::exists(tmp / "recordings" / "bottle_1")) << "a recording appears only once it is whole";
    int guard = 0;
    while (doc.generating() && guard++ < 100) studio.renderFrames(1);
    ASSERT_FALSE(doc.generating());
    EXPECT_EQ(doc.playback.recordingName(), "bottle_1");
    EXPECT_EQ(doc.playback.frameCount(), 40);
    EXPECT_TRUE(fs::exists(tmp / "recordings" / "bottle_1" / "truth.json"));
    // project.json lists it, and keeps what it held before.
    const project::Project reloaded = project::Project::load(tmp.path());
    ASSERT_NE(reloaded.find("bottle_1"), nullptr);
    EXPECT_EQ(reloaded.document.value("custom_field", ""), "kept");
    // A second one with the same name gets a free one; cancelling leaves nothing behind.
    doc.startGeneration("bottle_1", generator);
    EXPECT_EQ(doc.generationName(), "bottle_1_2");
    studio.renderFrames(2);
    doc.cancelGeneration();
    studio.renderFrames(2);
    EXPECT_FALSE(fs::exists(tmp / "recordings" / "bottle_1_2"));
    EXPECT_EQ(project::Project::load(tmp.path()).recordings.size(), 1u);
    // A type the paper does not demonstrate on the object is refused with a message.
    EXPECT_THROW(doc.startGeneration("x", {{"kind", "virtual-kinect"}, {"object", "bottle"}, {"grasp", 7}}),
                 InputError);
}

// A project received from someone else whose paths lead out of its folder is refused with the file
// and field named; the project open before stays open, and nothing is read or written elsewhere.
TEST(Document, RefusesAProjectWhosePathsLeadOutOfItsFolder) {
    test::TempDir tmp;
    fs::create_directories(tmp / "good");
    std::ofstream(tmp / "good" / "project.json")
        << R"({"format": "grasp-studio-project", "version": 1, "name": "good", "recordings": []})";
    fs::create_directories(tmp / "received");
    std::ofstream(tmp / "received" / "project.json") << R"({"format": "grasp-studio-project", "version": 1,
        "name": "received", "recordings": [{"name": "r", "path": "../good",
        "generator": {"kind": "tabletop-demo", "frames": 4}}]})";
    HeadlessStudio studio(HeadlessOptions{640, 400, 0.05});
    Document& doc = studio.document();
    doc.openProject(tmp / "good");
    try {
        doc.openProject(tmp / "received");
        ADD_FAILURE() << "the project was opened";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("recordings[0].path '../good' leads outside the project folder"),
                  std::string::npos)
            << e.what();
    }
    ASSERT_TRUE(doc.project());
    EXPECT_EQ(doc.project()->name, "good");
    EXPECT_THROW(doc.startGeneration("../../escape", {{"kind", "tabletop-demo"}, {"frames", 4}}), InputError);
    EXPECT_FALSE(fs::exists(tmp / "escape"));
}

TEST(DatabasePanel, CuratesWithClicksKeysAndUndo) {
    test::TempDir tmp;
    HeadlessStudio studio(HeadlessOptions{1280, 800, 1.0 / 30.0});
    {
        db::Database database = db::Database::create(tmp / "hands.sqlite");
        pipeline::SeedOptions options;
        options.per_type = 2;
        options.left_per_type = 0;  // the panel's golden holds these 18 right hands
        pipeline::seedDatabase(database, options);
    }
    Document& doc = studio.document();
    doc.openDatabase(tmp / "hands.sqlite");
    doc.focus_request = "database";
    studio.renderFrames(4);
    ASSERT_EQ(studio.ui().activeWorkspaceTab(), "database");
    const auto before = doc.database.database()->samples();
    ASSERT_GE(before.size(), 16u);

    // Click the first thumbnail, relabel it with a key, undo, redo, reject.
    studio.click(40, 80);
    const std::int64_t first = before.front().id;
    studio.pressKey("5");
    EXPECT_EQ(doc.database.database()->sample(first)->label, "5");
    studio.pressKey("ctrl+z");
    EXPECT_EQ(doc.database.database()->sample(first)->label, before.front().label);
    studio.pressKey("ctrl+y");
    EXPECT_EQ(doc.database.database()->sample(first)->label, "5");
    studio.pressKey("ctrl+z");
    studio.pressKey("r");
    EXPECT_EQ(doc.database.database()->sample(first)->status, db::SampleStatus::Rejected);
    studio.pressKey("r");
    EXPECT_EQ(doc.database.database()->sample(first)->status, db::SampleStatus::Active);

    studio.click(745, 318);  // Evaluate (leave-one-out), off the UI thread: a progress bar, then the
    doc.waitForTasks();      // confusion matrix and the suspects
    ASSERT_TRUE(doc.database.evaluation());
    EXPECT_GT(doc.database.evaluation()->total, 0);
    studio.renderFrames(2);
    const auto result = test::compareWithGolden(studio.screenshotWindow(), "studio", "database_panel");
    EXPECT_TRUE(result.passed) << result.report;
}

TEST(ObservationPanel, ObservesRecognisesAndShowsTheDistancePlotAndTheRoiStrip) {
    test::TempDir tmp;
    HeadlessStudio studio(HeadlessOptions{1280, 800, 1.0 / 30.0});
    {
        db::Database database = db::Database::create(tmp / "hands.sqlite");
        pipeline::SeedOptions options;
        options.per_type = 4;
        pipeline::seedDatabase(database, options);
    }
    synth::DemoOptions demo;
    demo.object = "mug";
    demo.human_type = 4;
    demo.seed = 31;
    synth::generateDemonstration(demo, tmp / "mug_4");
    Document& doc = studio.document();
    doc.openDatabase(tmp / "hands.sqlite");
    doc.openRecording((tmp / "mug_4").string());
    doc.observeRecording();
    ASSERT_TRUE(doc.observation.observation());
    ASSERT_EQ(doc.observation.observation()->status, perception::ObservationStatus::Ok)
        << doc.observation.observation()->message;
    ASSERT_TRUE(doc.observation.recognition());
    EXPECT_EQ((doc.observation.recognition()->human_type - 1) / 3, 1) << "a y-group type for a y approach";
    // The plot's truth curve is the recording's own, frame for frame.
    const auto truth_distances = readJsonFile(tmp / "mug_4" / "truth.json").at("hand_object_distance_m");
    ASSERT_EQ(doc.playback.truthDistances().size(), truth_distances.size());
    EXPECT_EQ(doc.playback.truthDistances().back().first, truth_distances.back().at(0).get<int>());
    doc.playback.goToFrame(doc.observation.recognition()->frame);
    doc.focus_request = "observation";
    studio.renderFrames(4);
    EXPECT_EQ(studio.ui().activeWorkspaceTab(), "observation");
    const auto strip = test::compareWithGolden(studio.screenshotWindow(), "studio", "observation_roi_strip");
    EXPECT_TRUE(strip.passed) << strip.report;
    // The 3D view shows the track, the contact box and the plane outline over the cloud.
    doc.focus_request = "3d";
    studio.renderFrames(4);
    const auto overlays = test::compareWithGolden(studio.screenshotView(), "studio", "observation_overlays_3d");
    EXPECT_TRUE(overlays.passed) << overlays.report;
    // A click on the distance plot goes to that frame: the plot spans the panel's width (x 6..940
    // for frames 0..89), so x 322 is frame 30.
    doc.focus_request = "observation";
    studio.renderFrames(2);
    studio.click(322, 200);
    EXPECT_NEAR(doc.playback.frameIndex(), 30, 1);
    // One click adds the ROI to the database.
    const size_t before = doc.database.database()->samples().size();
    doc.addRoiToDatabase("4");
    EXPECT_EQ(doc.database.database()->samples().size(), before + 1);

    // Observing another recording shows its own ROI: the strip's colour image (x 2..130, y 294..422
    // in this layout) is the dish's now, not the mug's.
    const cv::Rect roi_image(6, 298, 120, 120);
    doc.playback.goToFrame(doc.observation.recognition()->frame);
    studio.renderFrames(2);
    const cv::Mat mug_roi = studio.screenshotWindow()(roi_image).clone();
    synth::DemoOptions dish;
    dish.object = "dish";
    dish.human_type = 5;
    dish.seed = 14;
    dish.object_pose = Eigen::Vector3d(0.38, 0.03, -20.0);
    dish.frames = 75;
    synth::generateDemonstration(dish, tmp / "dish_5");
    doc.openRecording((tmp / "dish_5").string());
    doc.observeRecording();
    ASSERT_TRUE(doc.observation.recognition());
    doc.playback.goToFrame(doc.observation.recognition()->frame);
    studio.renderFrames(2);
    cv::Mat difference;
    cv::absdiff(studio.screenshotWindow()(roi_image), mug_roi, difference);
    EXPECT_GT(cv::countNonZero(difference.reshape(1) > 30), 1000) << "the strip still shows the mug's ROI";
}

namespace {

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

// The review of a grasp: the demo project's box_7 (the box from above, human type 7 -> robot type
// 5), observed, mapped with the type given (no database here), nudged, planned, posed and sent.
class GraspReviewTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        try {
            studio_ = new HeadlessStudio(HeadlessOptions{1280, 800, 1.0 / 30.0});
        } catch (const UnavailableError& e) {
            skip_reason_ = e.what();
            return;
        }
        tmp_ = new test::TempDir("grasp-review");
        synth::DemoOptions demo;
        demo.object = "box";
        demo.human_type = 7;
        demo.seed = 100;
        synth::generateDemonstration(demo, *tmp_ / "box_7");
        truth_ = readJsonFile(*tmp_ / "box_7" / "truth.json");
        Document& doc = studio_->document();
        doc.openRecording((*tmp_ / "box_7").string());
        doc.observeRecording();
    }
    static void TearDownTestSuite() {
        delete studio_;
        delete tmp_;
        studio_ = nullptr;
        tmp_ = nullptr;
    }
    // Mapped as the demonstrated type 7 and planned, as the Mapping and Dispatch tabs do.
    static void planAsType7(Document& doc) {
        doc.grasp.setHumanTypeOverride(7);
        doc.grasp.mapObservation();
        doc.grasp.planMapped(robot::ArmChoice::Auto);
        ASSERT_TRUE(doc.grasp.plan()) << doc.grasp.planReason();
    }
    void SetUp() override {
        if (!studio_) GTEST_SKIP() << "no EGL device here: " << skip_reason_;
        Document& doc = studio_->document();
        ASSERT_TRUE(doc.observation.observation());
        ASSERT_EQ(doc.observation.observation()->status, perception::ObservationStatus::Ok)
            << doc.observation.observation()->message;
        doc.grasp.editMapping(MappingSettings{}, "test: start from the observation alone");
        // Each test's screenshots start from the same view and keyboard focus (a click in the
        // log), whichever tests ran before it in this process.
        doc.frameCamera();
        studio_->click(640, 770);
        doc.log.clear();  // each test's screenshots show only its own log lines
    }
    // A click on the side column's empty space gives its open tab the keyboard focus.
    void focusSideColumn() { studio_->click(1110, 390); }
    static Eigen::Vector3d truthVector(const std::string& key) {
        const auto& v = truth_.at(key);
        return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
    }
    static HeadlessStudio* studio_;
    static test::TempDir* tmp_;
    static std::string skip_reason_;
    static nlohmann::json truth_;
};
HeadlessStudio* GraspReviewTest::studio_ = nullptr;
test::TempDir* GraspReviewTest::tmp_ = nullptr;
std::string GraspReviewTest::skip_reason_;
nlohmann::json GraspReviewTest::truth_;

}  // namespace

TEST_F(GraspReviewTest, MapsWithTheTypeAndUndoesEveryEdit) {
    Document& doc = studio_->document();
    // No database, so no recognised type: no mapping, and the reason says what to do.
    doc.grasp.mapObservation();
    EXPECT_FALSE(doc.grasp.mapping());
    EXPECT_NE(doc.grasp.mappingReason().find("override the type"), std::string::npos) << doc.grasp.mappingReason();

    doc.grasp.setHumanTypeOverride(7);  // maps again, as it was tried before
    ASSERT_TRUE(doc.grasp.mapping()) << doc.grasp.mappingReason();
    const grasping::GraspMapping g = *doc.grasp.mapping();
    EXPECT_EQ(g.robot_type, truth_.at("robot_type").get<int>());
    // Against the synthetic truth: the approach (down) and the width.
    EXPECT_LT(angleDeg(g.X_WA.linear().col(0), truthVector("approach_direction_W")), 5.0);
    EXPECT_NEAR(g.width_m, truth_.at("grasp_width_m").get<double>(), 0.005);
    // Table I, row 5, over the observed candidates' box: T at (x_ave, y_ave, z_min). (The camera
    // sees only the box's top, so z_min is the lowest covered point it saw, not the truth's.)
    const perception::Observation& o = *doc.observation.observation();
    EXPECT_NEAR(g.X_WT.translation().x(), 0.5 * (o.contact_min_W.x() + o.contact_max_W.x()), 1e-6);
    EXPECT_NEAR(g.X_WT.translation().y(), 0.5 * (o.contact_min_W.y() + o.contact_max_W.y()), 1e-6);
    EXPECT_NEAR(g.X_WT.translation().z(), o.contact_min_W.z(), 1e-6);

    // A nudge moves T (and C1, C2) along T's own z by the step; A stays.
    doc.grasp.nudgeTarget(2, 10.0);
    ASSERT_TRUE(doc.grasp.mapping());
    const Eigen::Vector3d moved = doc.grasp.mapping()->X_WT.translation() - g.X_WT.translation();
    EXPECT_LT((moved - 0.010 * g.X_WT.linear().col(2)).norm(), 1e-9);
    EXPECT_LT((doc.grasp.mapping()->c1_W - g.c1_W - moved).norm(), 1e-9);
    EXPECT_LT((doc.grasp.mapping()->X_WA.translation() - g.X_WA.translation()).norm(), 1e-12);
    doc.grasp.undoMapping();
    EXPECT_LT((doc.grasp.mapping()->X_WT.translation() - g.X_WT.translation()).norm(), 1e-12);
    doc.grasp.redoMapping();
    EXPECT_LT((doc.grasp.mapping()->X_WT.translation() - g.X_WT.translation() - moved).norm(), 1e-12);

    // Keys with the Mapping tab focused: 8 overrides the type (robot type 6), Ctrl+Z undoes it and
    // then the nudge, Ctrl+Y redoes.
    doc.focus_request = "mapping";
    studio_->renderFrames(3);
    EXPECT_EQ(studio_->ui().activeSideTab(), "mapping");
    focusSideColumn();
    studio_->pressKey("8");
    EXPECT_EQ(doc.grasp.mappingSettings().human_type_override, 8);
    EXPECT_EQ(doc.grasp.mapping()->robot_type, 6);
    studio_->pressKey("ctrl+z");
    EXPECT_EQ(doc.grasp.mapping()->robot_type, 5);
    studio_->pressKey("ctrl+z");
    EXPECT_LT((doc.grasp.mapping()->X_WT.translation() - g.X_WT.translation()).norm(), 1e-12);
    studio_->pressKey("ctrl+y");
    EXPECT_EQ(doc.grasp.mappingSettings().target_nudge_mm, Eigen::Vector3d(0, 0, 10));
    studio_->pressKey("ctrl+z");
    EXPECT_EQ(doc.grasp.mappingSettings().target_nudge_mm, Eigen::Vector3d::Zero());

    // Oriented mode, and back.
    doc.grasp.setMappingMode(grasping::MappingMode::Oriented);
    EXPECT_EQ(doc.grasp.mapping()->mode, grasping::MappingMode::Oriented);
    doc.grasp.undoMapping();
    EXPECT_EQ(doc.grasp.mapping()->mode, grasping::MappingMode::Paper);
    EXPECT_THROW(doc.grasp.setHumanTypeOverride(10), InputError);
}

TEST_F(GraspReviewTest, PlansPosesHiroAndMatchesTheReviewGolden) {
    Document& doc = studio_->document();
    doc.grasp.setHumanTypeOverride(7);
    doc.grasp.mapObservation();
    ASSERT_TRUE(doc.grasp.mapping()) << doc.grasp.mappingReason();
    doc.grasp.planMapped(robot::ArmChoice::Auto);
    ASSERT_TRUE(doc.grasp.plan()) << doc.grasp.planReason();
    const robot::Plan& plan = *doc.grasp.plan();
    EXPECT_TRUE(plan.safe()) << plan.refusal();
    ASSERT_NE(doc.grasp.robotModel(), nullptr);

    // The plan's goal is the mapped grasp (the planner may lift the target a little to keep the
    // fingers above the table); at the target waypoint the wrist holds the gripper frame there.
    double t_target = -1;
    for (const auto& w : plan.waypoints)
        if (w.name == "target") t_target = w.time_from_start_s;
    ASSERT_GE(t_target, 0.0);
    doc.grasp.setPlanTime(t_target);
    const Eigen::Isometry3d X_WG = doc.grasp.robotModel()->forward(plan.arm,
                                                                   robot::jointsAt(plan, doc.grasp.planTime())) *
                                   robot::X_LG();
    EXPECT_LT((plan.goal.X_WT.translation() - doc.grasp.mapping()->X_WT.translation()).norm(), 0.01);
    const Eigen::Vector3d p_WT_planned = plan.goal.X_WT.translation() -
                                         plan.target_raised_m * plan.goal.X_WT.linear().col(0);
    // (Within 5 mm: the planner's own adjustments, e.g. its approach tilt, move it a little.)
    EXPECT_LT((X_WG.translation() - p_WT_planned).norm(), 5e-3);
    EXPECT_LT(angleDeg(X_WG.linear().col(0), doc.grasp.mapping()->X_WT.linear().col(0)), 0.5);

    // Playback runs on the UI's frame time, apart from the recording's timeline, and stops at the end.
    const int frame = doc.playback.frameIndex();
    doc.grasp.setPlanTime(0.0);
    doc.grasp.setPlanPlaying(true);
    studio_->renderFrames(15);
    EXPECT_NEAR(doc.grasp.planTime(), 15.0 / 30.0, 1e-6);
    EXPECT_EQ(doc.playback.frameIndex(), frame);
    studio_->renderFrames(static_cast<int>(plan.duration_s() * 30.0) + 5);
    EXPECT_FALSE(doc.grasp.planPlaying());
    EXPECT_DOUBLE_EQ(doc.grasp.planTime(), plan.duration_s());

    // The review: the line, the contact box, the frames, the gripper at the target and HIRO with
    // its hand closing on the box.
    doc.grasp.setPlanTime(t_target);
    doc.playback.goToFrame(doc.observation.observation()->reference_frame);  // the box alone, before the hand came
    doc.camera.target_W = Eigen::Vector3d(0.33, 0.0, -0.07);
    doc.camera.distance_m = 0.8;
    doc.camera.yaw_deg = 320.0;
    doc.camera.pitch_deg = 38.0;
    doc.focus_request = "mapping";
    studio_->renderFrames(4);
    const cv::Mat view = studio_->screenshotView();
    const auto view_result = test::compareWithGolden(view, "studio", "grasp_review_3d");
    EXPECT_TRUE(view_result.passed) << view_result.report;
    const auto window_result = test::compareWithGolden(studio_->screenshotWindow(), "studio", "grasp_mapping_window");
    EXPECT_TRUE(window_result.passed) << window_result.report;
}

TEST_F(GraspReviewTest, DispatchesSafePlansAndRefusesUnsafeOnes) {
    Document& doc = studio_->document();
    ASSERT_NO_FATAL_FAILURE(planAsType7(doc));
    const size_t sent_before = doc.grasp.dispatchLog().size();

    // file: writes the trajectory and the script (a relative folder, so the panel's text, which the
    // golden holds, does not name the random temporary folder).
    const fs::path cwd = fs::current_path();
    fs::current_path(tmp_->path());
    const fs::path out = *tmp_ / "dispatch" / "box_7";
    doc.grasp.dispatchPlan("file:dispatch/box_7");
    fs::current_path(cwd);
    ASSERT_EQ(doc.grasp.dispatchLog().size(), sent_before + 1);
    EXPECT_TRUE(doc.grasp.dispatchLog().back().sent) << doc.grasp.dispatchLog().back().message;
    EXPECT_TRUE(fs::exists(out / "trajectory.json"));
    doc.grasp.dispatchPlan("usb");
    EXPECT_FALSE(doc.grasp.dispatchLog().back().sent);
    // sim knows the box from its marker in the demonstration: the grasp is held where it was shown.
    ASSERT_TRUE(doc.observation.objectPose());
    EXPECT_EQ(doc.observation.objectPose()->object, "box");
    ASSERT_TRUE(doc.grasp.plan()->goal.X_WO);
    doc.grasp.dispatchPlan("sim");
    EXPECT_TRUE(doc.grasp.dispatchLog().back().sent) << doc.grasp.dispatchLog().back().message;
    EXPECT_NE(doc.grasp.dispatchLog().back().message.find("grasp held"), std::string::npos)
        << doc.grasp.dispatchLog().back().message;

    // The panel: the checks in green, the playback, the targets and what was sent.
    doc.focus_request = "dispatch";
    studio_->renderFrames(4);
    EXPECT_EQ(studio_->ui().activeSideTab(), "dispatch");
    const auto result = test::compareWithGolden(studio_->screenshotWindow(), "studio", "dispatch_panel");
    EXPECT_TRUE(result.passed) << result.report;

    // Moved 60 cm sideways the target is out of HIRO's reach: no plan, with each arm's reason, and
    // dispatch refuses (writes nothing).
    doc.grasp.nudgeTarget(1, 600.0);
    doc.grasp.planMapped(robot::ArmChoice::Auto);
    EXPECT_FALSE(doc.grasp.plan());
    EXPECT_FALSE(doc.grasp.planReason().empty());
    const fs::path refused = *tmp_ / "dispatch" / "refused";
    doc.grasp.dispatchPlan("file:" + refused.string());
    EXPECT_FALSE(doc.grasp.dispatchLog().back().sent);
    EXPECT_NE(doc.grasp.dispatchLog().back().message.find("no plan"), std::string::npos)
        << doc.grasp.dispatchLog().back().message;
    EXPECT_FALSE(fs::exists(refused));
    doc.grasp.undoMapping();
}

// The Dispatch panel's sweep: off the UI thread (the window keeps drawing), held where the box was
// shown and out of reach 90 cm out, the map drawn in the panel (its golden), a cancelled sweep kept
// as far as it got, and a new mapping drops the map it no longer belongs to.
TEST_F(GraspReviewTest, SweepsTheGraspOverTheTableAndShowsWhereItHolds) {
    Document& doc = studio_->document();
    ASSERT_NO_FATAL_FAILURE(planAsType7(doc));
    pipeline::ReachabilityOptions o;
    o.x_min_m = 0.30, o.x_max_m = 0.90, o.step_m = 0.30;  // 0.30, 0.60, 0.90 out
    o.y_min_m = -0.30, o.y_max_m = 0.30;                  // -0.30, 0, 0.30 across
    o.yaw_offsets_deg = {0.0};
    doc.grasp.sweepTable(o);
    ASSERT_TRUE(doc.grasp.sweeping());
    int frames = 0;
    while (doc.grasp.sweeping()) {
        studio_->renderFrames(1);  // polls the task as the window does
        ++frames;
    }
    EXPECT_GT(frames, 1) << "the window drew while the sweep ran";
    const auto& map = doc.grasp.reachability();
    ASSERT_TRUE(map);
    ASSERT_EQ(map->poses.size(), 9u);
    EXPECT_TRUE(map->complete);
    const pipeline::ReachabilityPose& middle = map->poses[3];  // row y = 0, x = 0.30: where it was shown
    EXPECT_NEAR(middle.y_m, 0.0, 1e-9);
    EXPECT_TRUE(middle.held) << middle.outcome << ": " << middle.detail;
    for (int row = 0; row < 3; ++row) EXPECT_EQ(map->poses[3 * row + 2].outcome, "out of reach") << "0.90 m out";
    // The map on the table in the 3D view (the side panel's "Sent" list names a temporary folder).
    doc.focus_request = "dispatch";
    studio_->renderFrames(4);
    const auto result = test::compareWithGolden(studio_->screenshotView(), "studio", "reach_view");
    EXPECT_TRUE(result.passed) << result.report;

    pipeline::ReachabilityOptions wide;
    wide.yaw_offsets_deg = {-20.0, 0.0, 20.0};
    doc.grasp.sweepTable(wide);
    doc.grasp.cancelSweep();
    doc.grasp.waitForSweep();
    ASSERT_TRUE(doc.grasp.reachability());
    EXPECT_FALSE(doc.grasp.reachability()->complete);
    EXPECT_LT(doc.grasp.reachability()->poses.size(), 273u);
    doc.grasp.mapObservation();
    EXPECT_FALSE(doc.grasp.reachability()) << "the map belonged to the grasp before";
}

// Observing runs off the UI thread: the window keeps drawing with a progress bar, the result is
// the same as the one the suite started with, and a cancelled run leaves the observation as it was.
TEST_F(GraspReviewTest, ObservesOffTheUiThreadWithProgressAndCancels) {
    Document& doc = studio_->document();
    const perception::Observation before = *doc.observation.observation();
    doc.startObservation();
    EXPECT_TRUE(doc.observation.running());
    int frames_drawn = 0, last_done = 0;
    bool progress_in_order = true;
    while (doc.observation.running()) {
        const auto [done, total] = doc.observation.progress();
        progress_in_order = progress_in_order && done >= last_done && done <= total;
        last_done = done;
        doc.focus_request = "observation";
        studio_->renderFrames(1);  // polls: takes the result once it is there
        ++frames_drawn;
    }
    EXPECT_GT(frames_drawn, 0);
    EXPECT_TRUE(progress_in_order);
    ASSERT_TRUE(doc.observation.observation());
    EXPECT_EQ(doc.observation.observation()->approach_end_frame, before.approach_end_frame);
    EXPECT_EQ(doc.observation.observation()->contact_count, before.contact_count);
    EXPECT_EQ(doc.observation.observation()->track.size(), before.track.size());
    ASSERT_TRUE(doc.observation.objectPose());

    doc.log.clear();
    doc.startObservation();
    doc.observation.cancel();
    doc.waitForTasks();
    EXPECT_FALSE(doc.observation.running());
    ASSERT_TRUE(doc.observation.observation());
    EXPECT_EQ(doc.observation.observation()->track.size(), before.track.size()) << "a cancelled run changes nothing";
    bool logged = false;
    for (const auto& line : doc.log.lines()) logged = logged || line.text.find("cancelled") != std::string::npos;
    EXPECT_TRUE(logged);
}

// The operator's approach end goes through the document to the observation; a frame without the
// hand is refused in the log, naming it, and leaves the observation as it was.
TEST_F(GraspReviewTest, TakesTheOperatorsApproachEnd) {
    Document& doc = studio_->document();
    const perception::Observation before = *doc.observation.observation();
    const int chosen = before.approach_end_frame - 3;
    doc.observeRecording(-1, chosen);
    ASSERT_TRUE(doc.observation.observation());
    EXPECT_EQ(doc.observation.observation()->approach_end_frame, chosen);
    EXPECT_TRUE(doc.observation.observation()->approach_end_by_operator);

    doc.log.clear();
    doc.observeRecording(-1, 0);
    ASSERT_TRUE(doc.observation.observation());
    EXPECT_EQ(doc.observation.observation()->approach_end_frame, chosen) << "a refused frame changes nothing";
    bool named = false;
    for (const auto& line : doc.log.lines())
        named = named || line.text.find("frame 0, shows no hand") != std::string::npos;
    EXPECT_TRUE(named);

    doc.observeRecording();  // as the suite found it
    EXPECT_EQ(doc.observation.observation()->approach_end_frame, before.approach_end_frame);
    EXPECT_FALSE(doc.observation.observation()->approach_end_by_operator);
}

// A ros dispatch waits seconds for the master: it runs off the UI thread, and with no master there
// it lands in the dispatch log as not sent, naming the master.
TEST_F(GraspReviewTest, RosDispatchRunsOffTheUiThread) {
    Document& doc = studio_->document();
    ASSERT_NO_FATAL_FAILURE(planAsType7(doc));
    const char* saved = std::getenv("ROS_MASTER_URI");
    const std::string restore = saved ? saved : "";
    ::setenv("ROS_MASTER_URI", "http://127.0.0.1:9", 1);  // the discard port: nothing answers XML-RPC there
    const size_t sent_before = doc.grasp.dispatchLog().size();
    doc.grasp.dispatchPlan("ros");
    EXPECT_TRUE(doc.grasp.dispatching());
    EXPECT_EQ(doc.grasp.dispatchLog().size(), sent_before) << "nothing lands before the worker is done";
    doc.grasp.dispatchPlan("sim");  // refused while ros is under way
    EXPECT_NE(doc.grasp.dispatchLog().back().message.find("still sending"), std::string::npos)
        << doc.grasp.dispatchLog().back().message;
    while (doc.grasp.dispatching()) studio_->renderFrames(1);
    if (saved) ::setenv("ROS_MASTER_URI", restore.c_str(), 1);
    else ::unsetenv("ROS_MASTER_URI");
    ASSERT_EQ(doc.grasp.dispatchLog().size(), sent_before + 2);
    EXPECT_EQ(doc.grasp.dispatchLog().back().target, "ros");
    EXPECT_FALSE(doc.grasp.dispatchLog().back().sent);
    EXPECT_NE(doc.grasp.dispatchLog().back().message.find("127.0.0.1:9"), std::string::npos)
        << doc.grasp.dispatchLog().back().message;
    doc.grasp.setHumanTypeOverride(0);
}

// The timeline's stage marks: [ and ] step through the reference frame, the approach end and the
// final grasp stage's ends; the buttons and the headless action jump to the named ones; the
// hand-object distance runs under the slider (golden timeline_marks).
TEST_F(GraspReviewTest, TimelineJumpsBetweenTheStageMarks) {
    Document& doc = studio_->document();
    const perception::Observation& o = *doc.observation.observation();
    const std::vector<int> marks = stageMarks(&o);
    ASSERT_GE(marks.size(), 3u);
    const int frame_before = doc.playback.frameIndex();  // the tests after this one start where it was
    EXPECT_TRUE(std::is_sorted(marks.begin(), marks.end()));
    doc.playback.goToFrame(0);
    std::vector<int> visited;
    for (size_t i = 0; i <= marks.size(); ++i) {
        studio_->pressKey("]");
        visited.push_back(doc.playback.frameIndex());
    }
    std::vector<int> expected(marks.begin() + (marks.front() == 0 ? 1 : 0), marks.end());
    expected.push_back(marks.back());  // past the last mark the frame stays
    if (marks.front() == 0) expected.push_back(marks.back());
    visited.resize(expected.size());
    EXPECT_EQ(visited, expected);
    studio_->pressKey("[");
    EXPECT_EQ(doc.playback.frameIndex(), marks[marks.size() - 2]);
    doc.jumpToMark("approach_end");
    EXPECT_EQ(doc.playback.frameIndex(), o.approach_end_frame);
    doc.jumpToMark("final_grasp");
    EXPECT_EQ(doc.playback.frameIndex(), o.final_begin);
    doc.jumpToMark("reference");
    EXPECT_EQ(doc.playback.frameIndex(), o.reference_frame);
    EXPECT_THROW(doc.jumpToMark("previous"), InputError) << "nothing before the reference frame";
    EXPECT_THROW(doc.jumpToMark("the end"), InputError);
    doc.jumpToMark("approach_end");
    // The same tabs in front however the tests before it left them (ctest runs it alone).
    doc.focus_request = "info";
    studio_->renderFrames(2);
    doc.focus_request = "observation";
    studio_->renderFrames(3);
    const auto shot = test::compareWithGolden(studio_->screenshotWindow(), "studio", "timeline_marks");
    EXPECT_TRUE(shot.passed) << shot.report;
    doc.playback.goToFrame(frame_before);
}

TEST(HeadlessScript, MapsPlansPosesAndDispatches) {
    test::TempDir tmp;
    {
        HeadlessStudio studio(HeadlessOptions{320, 240, 0.05});  // a context only to render the demonstration
        synth::DemoOptions demo;
        demo.object = "box";
        demo.human_type = 7;
        demo.seed = 100;
        synth::generateDemonstration(demo, tmp / "box_7");
    }
    std::ofstream(tmp.path() / "review.json") << R"({
      "format": "grasp-studio-script", "version": 1,
      "window": {"width": 640, "height": 400},
      "actions": [
        {"do": "open_recording", "path": "box_7"},
        {"do": "observe"},
        {"do": "map", "type": 7, "mode": "paper"},
        {"do": "nudge_target", "axis": "y", "mm": 5},
        {"do": "plan", "arm": "auto"},
        {"do": "plan_time", "t": 2.5},
        {"do": "dispatch", "to": "file:sent"},
        {"do": "sweep", "x_range": [0.30, 0.30], "y_range": [0.0, 0.0], "yaw": [0]},
        {"do": "screenshot", "path": "review.png", "region": "3d_view"}
      ]})";
    const auto result = runHeadlessScript(tmp.path() / "review.json", tmp.path() / "script_out");
    ASSERT_EQ(result.screenshots.size(), 1u);
    EXPECT_TRUE(fs::exists(tmp.path() / "script_out" / "sent" / "trajectory.json"));
    std::ofstream(tmp.path() / "bad.json") << R"({"format": "grasp-studio-script", "version": 1,
      "actions": [{"do": "nudge_target", "axis": "w", "mm": 5}]})";
    try {
        runHeadlessScript(tmp.path() / "bad.json", tmp.path() / "script_out");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("actions[0].axis"), std::string::npos) << e.what();
    }
    std::ofstream(tmp.path() / "bad_sweep.json") << R"({"format": "grasp-studio-script", "version": 1,
      "actions": [{"do": "sweep", "x_range": [0.3]}]})";
    try {
        runHeadlessScript(tmp.path() / "bad_sweep.json", tmp.path() / "script_out");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("actions[0].x_range"), std::string::npos) << e.what();
    }
}

// The Record tab: a recording replayed as a live source into a project, with its newest colour and
// depth and the counts, then added to the project and opened; and the Import action on a TUM folder.
TEST_F(HeadlessStudioTest, RecordTabRecordsAReplayedSourceAndImportsAFolder) {
    test::TempDir project;
    std::ofstream(project / "project.json")
        << R"({"format": "grasp-studio-project", "version": 1, "name": "lab", "recordings": []})";
    Document& doc = studio_->document();
    doc.openProject(project.path());
    doc.startRecording("replay:" + (*tmp_ / "tabletop").string(), "box_demo", 12);
    int guard = 0;
    while (doc.capture.running() && guard++ < 2000) studio_->renderFrames(1);
    ASSERT_FALSE(doc.capture.running());
    ASSERT_TRUE(doc.capture.last()) << doc.log.lines().back().text;
    EXPECT_EQ(doc.capture.last()->frames, 12);
    EXPECT_EQ(doc.playback.recordingName(), "box_demo") << "opened on the timeline";
    EXPECT_EQ(doc.playback.frameCount(), 12);
    ASSERT_NE(project::Project::load(project.path()).find("box_demo"), nullptr) << "added to the project";
    doc.playback.goToFrame(0);
    doc.focus_request = "record";
    doc.log.clear();  // its lines name this run's temporary folders
    studio_->renderFrames(3);
    const auto recorded = test::compareWithGolden(studio_->screenshotWindow(), "studio", "record_panel_replay");
    EXPECT_TRUE(recorded.passed) << recorded.report;

    // Import: the same recording written as a TUM folder comes in under a free name. The folder's
    // path is fixed: the Recording tab shows it in the golden.
    const rgbd::RecordingReader source(*tmp_ / "tabletop");
    const fs::path incoming = fs::temp_directory_path() / "grasp-golden-import" / "incoming";
    fs::remove_all(incoming.parent_path());
    fs::create_directories(incoming / "rgb");
    fs::create_directories(incoming / "depth");
    std::ofstream rgb(incoming / "rgb.txt"), depth(incoming / "depth.txt");
    for (int i = 0; i < 6; ++i) {
        const rgbd::RgbdFrame f = source.readFrame(i);
        const std::string name = std::to_string(100 + i) + ".png";
        cv::imwrite((incoming / "rgb" / name).string(), f.color);
        cv::Mat tum;
        f.depth_mm.convertTo(tum, CV_16UC1, 5.0);
        cv::imwrite((incoming / "depth" / name).string(), tum);
        rgb << 100 + i / 30.0 << " rgb/" << name << "\n";
        depth << 100 + i / 30.0 << " depth/" << name << "\n";
    }
    rgb.close();
    depth.close();
    doc.startImport(incoming.string(), "box_demo");
    guard = 0;
    while (doc.capture.running() && guard++ < 2000) studio_->renderFrames(1);
    EXPECT_EQ(doc.playback.recordingName(), "box_demo_2") << "a free name beside the first";
    EXPECT_EQ(doc.playback.frameCount(), 6);
    doc.focus_request = "record";
    doc.log.clear();
    studio_->renderFrames(3);
    const auto imported = test::compareWithGolden(studio_->screenshotWindow(), "studio", "record_panel_import");
    EXPECT_TRUE(imported.passed) << imported.report;
    fs::remove_all(incoming.parent_path());
}

// The Record tab's Calibrate: a scene with the board of assets/boards lying on the table, its camera
// pose not known (as a sensor writes it), calibrated from the board; the recording is read again
// with the pose, which is the rendered one within the issue's 5 mm and 0.3 degrees.
TEST_F(HeadlessStudioTest, RecordTabCalibratesTheOpenRecordingFromABoard) {
    test::TempDir project;
    std::ofstream(project / "project.json") << R"({"format": "grasp-studio-project", "version": 1, "name": "lab",
        "recordings": [{"name": "board_scene", "path": "recordings/board_scene", "generator": null}]})";
    synth::DemoOptions scene;
    scene.object = "box";
    scene.with_hand = false;
    scene.frames = 4;
    scene.seed = 41;
    for (const perception::BoardMarker& m :
         perception::loadCalibrationBoard(fs::path(GRASP_SOURCE_DIR) / "assets" / "boards" / "hiro_table.json").markers)
        scene.board.push_back({m.id, m.size_m, m.X_WM});
    synth::generateDemonstration(scene, project / "recordings" / "board_scene");
    const Eigen::Isometry3d truth = scene.camera.X_WC();
    nlohmann::json info = readJsonFile(project / "recordings" / "board_scene" / "recording.json");
    info["X_WC"] = nullptr;
    writeJsonFileAtomic(project / "recordings" / "board_scene" / "recording.json", info);

    Document& doc = studio_->document();
    doc.openProject(project.path());
    ASSERT_EQ(doc.playback.recordingName(), "board_scene");
    EXPECT_FALSE(doc.playback.recording()->info().camera_pose_known);
    EXPECT_THROW(doc.startCalibration("boards/../../etc/passwd"), InputError) << "no way out of the two folders";
    doc.startCalibration("boards/hiro_table.json");
    int guard = 0;
    while (doc.capture.calibrating() && guard++ < 2000) studio_->renderFrames(1);
    ASSERT_TRUE(doc.capture.lastCalibration()) << doc.log.lines().back().text;
    const rgbd::RecordingInfo& calibrated = doc.playback.recording()->info();
    ASSERT_TRUE(calibrated.camera_pose_known) << "the recording was read again with its new X_WC";
    EXPECT_LE((calibrated.X_WC.translation() - truth.translation()).norm(), 0.005);
    EXPECT_LE(Eigen::AngleAxisd(calibrated.X_WC.linear() * truth.linear().transpose()).angle() * 180 / M_PI, 0.3);
    doc.focus_request = "record";
    doc.log.clear();  // its lines name this run's temporary folders
    studio_->renderFrames(3);
    const auto shot = test::compareWithGolden(studio_->screenshotWindow(), "studio", "record_panel_calibrated");
    EXPECT_TRUE(shot.passed) << shot.report;
}
