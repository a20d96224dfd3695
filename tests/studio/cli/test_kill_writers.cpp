// Kill tests for the commands that write a project's files: `prepare` (its generated recordings, 50
// runs, and the seeded hand-pose database, 10 runs of its longer seeding) and `teach` (its report
// folder, 50 runs), killed with SIGKILL at random moments over a whole run. Afterwards every visible file is whole: recordings validate, the
// database passes PRAGMA integrity_check with all its samples, JSON parses, pictures decode, the
// report's HTML is complete. A killed writer's temporary files are hidden (a leading dot) and
// nothing reads them.
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>

#include <gtest/gtest.h>

#include "core/image_file.h"
#include "core/json_fields.h"
#include "db/database.h"
#include "pipeline/seed_database.h"
#include "rgbd/recording.h"
#include "support/egl_fixture.h"
#include "support/kill_run.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;
using namespace grasp;

namespace {

void writeProject(const fs::path& dir, const nlohmann::json& recordings) {
    nlohmann::json p = {
        {"format", "grasp-studio-project"}, {"version", 1}, {"name", "kill"}, {"recordings", recordings}};
    fs::create_directories(dir);
    writeJsonFileAtomic(dir / "project.json", p);
}

std::string readText(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Every visible file under `dir` is whole; returns how many were checked.
int expectEveryVisibleFileWhole(const fs::path& dir, int run) {
    int checked = 0;
    for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
        const fs::path& p = it->path();
        if (p.filename().string()[0] == '.') {
            if (it->is_directory()) it.disable_recursion_pending();
            continue;
        }
        if (!it->is_regular_file()) continue;
        const std::string ext = p.extension().string();
        try {
            if (ext == ".json") (void)readJsonFile(p);
            if (ext == ".png") (void)readImageFile(p);
            if (ext == ".html") {
                const std::string text = readText(p);
                EXPECT_NE(text.find("</html>"), std::string::npos) << "run " << run << ": " << p << " is cut short";
            }
            if (ext == ".sqlite") {
                db::Database db = db::Database::open(p);
                EXPECT_EQ(db.integrityCheck(), "ok") << "run " << run << ": " << p;
                const pipeline::SeedOptions seed;  // what prepare seeds: right hands and half as many left
                EXPECT_EQ(db.samples({}).size(), static_cast<size_t>(9 * (seed.per_type + seed.leftPerType())))
                    << "run " << run << ": " << p << " is not the whole seed";
            }
            if (p.filename() == "recording.json") (void)rgbd::validateRecording(p.parent_path());
        } catch (const std::exception& e) {
            ADD_FAILURE() << "run " << run << ": " << e.what();
        }
        ++checked;
    }
    return checked;
}

struct KillRuns {
    int killed = 0, files_checked = 0;
};

// `runs` runs of `args`, each killed at a random moment up to the length of a clean run.
KillRuns killRuns(int runs, const std::vector<std::string>& args, const fs::path& written, int clean_ms,
                  const std::function<void()>& before_each = {}) {
    KillRuns k;
    std::mt19937 rng(23);
    std::uniform_int_distribution<int> when(0, clean_ms);
    for (int run = 0; run < runs; ++run) {
        if (before_each) before_each();
        k.killed += test::runAndKill(args, when(rng));
        k.files_checked += expectEveryVisibleFileWhole(written, run);
    }
    return k;
}

const nlohmann::json kDemonstration = {{"name", "box_7"},
                                       {"path", "recordings/box_7"},
                                       {"generator",
                                        {{"kind", "virtual-kinect"},
                                         {"object", "box"},
                                         {"grasp", 7},
                                         {"seed", 100},
                                         {"object_pose", {0.52, 0.0, 0.0}},
                                         {"frames", 90}}}};
// The box moved and turned, where teach plans the grasp (as in projects/demo).
const nlohmann::json kMoved = {{"name", "box_moved"},
                               {"path", "recordings/box_moved"},
                               {"generator",
                                {{"kind", "virtual-kinect"},
                                 {"object", "box"},
                                 {"with_hand", false},
                                 {"seed", 200},
                                 {"object_pose", {0.4, 0.12, 30.0}},
                                 {"frames", 10}}}};

}  // namespace

class KillWriters : public test::EglTest {};

TEST_F(KillWriters, PrepareLeavesWholeRecordingsAndAWholeDatabaseOrNone) {
    test::TempDir tmp;
    const fs::path project = tmp / "project";
    nlohmann::json short_demonstration = kDemonstration;  // the shortest a demonstration may be: runs stay short
    short_demonstration["generator"]["frames"] = 40;
    writeProject(
        project,
        {short_demonstration,
         {{"name", "table"}, {"path", "recordings/table"}, {"generator", {{"kind", "tabletop-demo"}, {"frames", 4}}}}});
    const std::vector<std::string> seed_args = {"prepare", project.string()};
    ASSERT_FALSE(test::runAndKill(seed_args, 10 * 60 * 1000));
    ASSERT_EQ(rgbd::validateRecording(project / "recordings/box_7").frame_count, 40);
    ASSERT_TRUE(fs::exists(project / "hand_poses.sqlite"));

    // Regenerating the recordings (the database is there, so it is not seeded again): 50 runs.
    const std::vector<std::string> force_args = {"prepare", project.string(), "--force"};
    const int generate_ms = test::cleanRunMs(force_args);
    const KillRuns generating = killRuns(50, force_args, project, generate_ms);
    std::printf("prepare --force (%d ms clean): %d of 50 killed, %d files checked\n", generate_ms, generating.killed,
                generating.files_checked);
    EXPECT_GE(generating.killed, 25) << "most runs are killed before they end";

    // Seeding the database anew (the recordings are there): 10 runs, as a seeding run is long.
    // The kill window is a seeding run's own length (the recordings are there by now).
    fs::remove(project / "hand_poses.sqlite");
    const int seed_ms = test::cleanRunMs(seed_args);
    const KillRuns seeding = killRuns(10, seed_args, project, seed_ms,
                                      [&] { fs::remove(project / "hand_poses.sqlite"); });
    std::printf("prepare seeding (%d ms clean): %d of 10 killed, %d files checked\n", seed_ms, seeding.killed,
                seeding.files_checked);
    EXPECT_GE(seeding.killed, 5) << "most runs are killed before they end";
    // A run to its end after all that: the database is there, whole, and no stale seed is left.
    EXPECT_FALSE(test::runAndKill(seed_args, 10 * 60 * 1000));
    EXPECT_TRUE(fs::exists(project / "hand_poses.sqlite"));
    EXPECT_FALSE(fs::exists(project / ".hand_poses.sqlite.seeding"));
    expectEveryVisibleFileWhole(project, -1);
}

TEST_F(KillWriters, TeachLeavesEveryReportFileWhole) {
    test::TempDir tmp;
    const fs::path project = tmp / "project", out = tmp / "teach";
    writeProject(project, {kDemonstration, kMoved});
    ASSERT_FALSE(test::runAndKill({"prepare", project.string()}, 10 * 60 * 1000));
    const std::vector<std::string> args = {"teach", project.string(), "--out", out.string()};
    const int teach_ms = test::cleanRunMs(args);
    ASSERT_TRUE(fs::exists(out / "report.json")) << "a clean teach writes its report";
    const KillRuns k = killRuns(50, args, out, teach_ms);
    std::printf("teach (%d ms clean): %d of 50 killed, %d files checked\n", teach_ms, k.killed, k.files_checked);
    EXPECT_GE(k.killed, 25) << "most runs are killed before they end";
    EXPECT_GT(k.files_checked, 50 * 3);
    EXPECT_TRUE(fs::exists(out / "box_7" / "plan.json"))
        << "the case plans, so its plan and simulation are written too";
}

// calibrate writes calibration.json and then X_WC into recording.json, each atomically: killed at any
// moment, both files are whole, and a recording.json with the new pose always has its account.
TEST_F(KillWriters, CalibrateLeavesTheOldPoseOrTheNewOneWithItsAccount) {
    test::TempDir tmp;
    const fs::path rec = tmp / "scene", board = fs::path(GRASP_SOURCE_DIR) / "assets" / "boards" / "hiro_table.json";
    ASSERT_FALSE(test::runAndKill(
        {"synth", "--object", "box", "--no-hand", "--frames", "10", "--board", board.string(), "--out", rec.string()},
        10 * 60 * 1000));
    nlohmann::json unknown = readJsonFile(rec / "recording.json");
    unknown["X_WC"] = nullptr;
    const auto reset = [&] {
        writeJsonFileAtomic(rec / "recording.json", unknown);
        fs::remove(rec / "calibration.json");
    };
    const std::vector<std::string> args = {"calibrate", rec.string(), "--board", board.string()};
    reset();
    const int clean_ms = test::cleanRunMs(args);
    int calibrated = 0;
    const KillRuns k = killRuns(50, args, rec, clean_ms, [&] {
        if (fs::exists(rec / "recording.json") && !readJsonFile(rec / "recording.json").at("X_WC").is_null()) {
            ++calibrated;
            EXPECT_TRUE(fs::exists(rec / "calibration.json")) << "a calibrated recording.json without its account";
        }
        reset();
    });
    std::printf("calibrate (%d ms clean): %d of 50 killed, %d files checked, %d runs left the new pose\n", clean_ms,
                k.killed, k.files_checked, calibrated);
    EXPECT_GE(k.killed, 25) << "most runs are killed before they end";
}
