// The headless studio: golden screenshots of the whole window and of the 3D view, the timeline's
// keyboard shortcuts, and scripted sessions.
#include <fstream>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"
#include "headless/headless_script.h"
#include "headless/headless_studio.h"
#include "db/database.h"
#include "pipeline/seed_database.h"
#include "project/project.h"
#include "studio_ui.h"
#include "support/golden_image.h"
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
    doc.goToFrame(20);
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
    ASSERT_EQ(doc.frameIndex(), 0);
    studio_->pressKey("right");
    studio_->pressKey("right");
    EXPECT_EQ(doc.frameIndex(), 2);
    studio_->pressKey("left");
    EXPECT_EQ(doc.frameIndex(), 1);
    studio_->pressKey("end");
    EXPECT_EQ(doc.frameIndex(), doc.frameCount() - 1);
    studio_->pressKey("right");
    EXPECT_EQ(doc.frameIndex(), doc.frameCount() - 1) << "stepping past the end stays on the last frame";
    studio_->pressKey("home");
    EXPECT_EQ(doc.frameIndex(), 0);
    EXPECT_THROW(studio_->pressKey("f13"), InputError);
}

TEST_F(HeadlessStudioTest, SpacePlaysAtTheRecordingsFrameRate) {
    Document& doc = studio_->document();
    studio_->pressKey("space");  // two UI frames of 1/30 s each: the press and the release
    ASSERT_TRUE(doc.playing());
    const int start = doc.frameIndex();
    studio_->renderFrames(10);  // 10 more frames of 1/30 s at 30 fps
    EXPECT_EQ(doc.frameIndex() - start, 10);
    studio_->pressKey("space");
    EXPECT_FALSE(doc.playing());
    const int paused_at = doc.frameIndex();
    studio_->renderFrames(5);
    EXPECT_EQ(doc.frameIndex(), paused_at);
    // Playing to the end stops there.
    studio_->pressKey("space");
    studio_->renderFrames(100);
    EXPECT_FALSE(doc.playing());
    EXPECT_EQ(doc.frameIndex(), doc.frameCount() - 1);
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
    EXPECT_EQ(doc.frameIndex(), 2);
    ASSERT_FALSE(doc.log.lines().empty());
    EXPECT_EQ(doc.log.lines().back().level, LogLevel::Error);
    EXPECT_NE(doc.log.lines().back().text.find("000003.png: unreadable PNG"), std::string::npos);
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
}

TEST(GeneratePanel, RendersADemonstrationIntoTheProjectAndOpensIt) {
    test::TempDir tmp;
    std::ofstream(tmp / "project.json") << R"({"format": "grasp-studio-project", "version": 1, "name": "gen",
        "custom_field": "kept", "recordings": []})";
    HeadlessStudio studio(HeadlessOptions{640, 400, 0.05});
    Document& doc = studio.document();
    doc.openProject(tmp.path());
    const nlohmann::json generator = {{"kind", "virtual-kinect"}, {"object", "bottle"}, {"grasp", 1}, {"seed", 3},
                                      {"frames", 40}, {"noise", false}};
    doc.startGeneration("bottle_1", generator);
    ASSERT_TRUE(doc.generating());
    studio.renderFrames(5);  // one rendered demonstration frame per UI frame
    EXPECT_EQ(doc.generationProgress(), std::make_pair(5, 40));
    EXPECT_FALSE(fs::exists(tmp / "recordings" / "bottle_1")) << "a recording appears only once it is whole";
    int guard = 0;
    while (doc.generating() && guard++ < 100) studio.renderFrames(1);
    ASSERT_FALSE(doc.generating());
    EXPECT_EQ(doc.recordingName(), "bottle_1");
    EXPECT_EQ(doc.frameCount(), 40);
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
    EXPECT_THROW(doc.startGeneration("x", {{"kind", "virtual-kinect"}, {"object", "bottle"}, {"grasp", 7}}), InputError);
}

TEST(DatabasePanel, CuratesWithClicksKeysAndUndo) {
    test::TempDir tmp;
    HeadlessStudio studio(HeadlessOptions{1280, 800, 1.0 / 30.0});
    {
        db::Database database = db::Database::create(tmp / "hands.sqlite");
        pipeline::SeedOptions options;
        options.per_type = 2;
        pipeline::seedDatabase(database, options);
    }
    Document& doc = studio.document();
    doc.openDatabase(tmp / "hands.sqlite");
    doc.focus_request = "database";
    studio.renderFrames(4);
    ASSERT_EQ(studio.ui().activeWorkspaceTab(), "database");
    const auto before = doc.database()->samples();
    ASSERT_GE(before.size(), 16u);

    // Click the first thumbnail, relabel it with a key, undo, redo, reject.
    studio.click(40, 80);
    const std::int64_t first = before.front().id;
    studio.pressKey("5");
    EXPECT_EQ(doc.database()->sample(first)->label, "5");
    studio.pressKey("ctrl+z");
    EXPECT_EQ(doc.database()->sample(first)->label, before.front().label);
    studio.pressKey("ctrl+y");
    EXPECT_EQ(doc.database()->sample(first)->label, "5");
    studio.pressKey("ctrl+z");
    studio.pressKey("r");
    EXPECT_EQ(doc.database()->sample(first)->status, db::SampleStatus::Rejected);
    studio.pressKey("r");
    EXPECT_EQ(doc.database()->sample(first)->status, db::SampleStatus::Active);

    studio.click(745, 318);  // Evaluate (leave-one-out): the confusion matrix and the suspects appear
    studio.renderFrames(2);
    const auto result = test::compareWithGolden(studio.screenshotWindow(), "studio", "database_panel");
    EXPECT_TRUE(result.passed) << result.report;
}

TEST(ObservationPanel, ObservesRecognisesAndShowsTheRoiStrip) {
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
    ASSERT_TRUE(doc.observation());
    ASSERT_EQ(doc.observation()->status, perception::ObservationStatus::Ok) << doc.observation()->message;
    ASSERT_TRUE(doc.recognition());
    EXPECT_EQ((doc.recognition()->human_type - 1) / 3, 1) << "a y-group type for a y approach";
    doc.goToFrame(doc.recognition()->frame);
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
    // One click adds the ROI to the database.
    const size_t before = doc.database()->samples().size();
    doc.addRoiToDatabase("4");
    EXPECT_EQ(doc.database()->samples().size(), before + 1);
}
