// Kill tests: `import` and `record` replacing a recording are killed with SIGKILL at random moments,
// 50 times each. Afterwards the recording under the target's name is always whole (it validates) and
// is either the old one or the new one; what a killed writer left in hidden folders is removed by the
// next writer of that name.
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "rgbd/recording.h"
#include "support/kill_run.h"
#include "support/random_recording.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;
using namespace grasp;

namespace {

struct Outcomes {
    int killed = 0, old_kept = 0, new_whole = 0;
};

Outcomes killRepeatedly(const fs::path& dir, const std::vector<std::string>& args, int old_frames, int new_frames,
                        int max_ms) {
    Outcomes o;
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> when(0, max_ms);
    for (int run = 0; run < 50; ++run) {
        o.killed += test::runAndKill(args, when(rng));
        const rgbd::RecordingInfo info = rgbd::validateRecording(dir / "target");  // throws when not whole
        if (info.frame_count == old_frames) ++o.old_kept;
        else if (info.frame_count == new_frames) ++o.new_whole;
        else ADD_FAILURE() << "run " << run << ": " << info.frame_count << " frames, neither old nor new";
        // Old or new: put the old one back for the next run.
        if (info.frame_count == new_frames) test::writeRandomRecording(dir / "target", old_frames, 32, 24);
        for (const auto& e : fs::directory_iterator(dir)) {
            const std::string name = e.path().filename().string();
            EXPECT_TRUE(name == "target" || name == "source" || name[0] == '.')
                << "run " << run << ": " << name << " appeared beside the recording";
        }
    }
    return o;
}

void expectNoLeftoversAfterACleanRun(const fs::path& dir, const std::vector<std::string>& args) {
    EXPECT_FALSE(test::runAndKill(args, 60000)) << "a run to its end";
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".target."), std::string::npos)
            << e.path() << " was left by a killed writer and not removed by the next one";
}

}  // namespace

TEST(KillTest, ImportReplacingARecordingLeavesTheOldOneOrTheNewOneWhole) {
    test::TempDir tmp;
    test::writeRandomRecording(tmp / "source", 40, 320, 240);
    test::writeRandomRecording(tmp / "target", 3, 32, 24);
    const std::vector<std::string> args = {"import", (tmp / "source").string(), "--out", (tmp / "target").string(),
                                           "--force"};
    const Outcomes o = killRepeatedly(tmp.path(), args, 3, 40, 900);
    std::printf("import: %d of 50 runs killed; old kept %d, new whole %d\n", o.killed, o.old_kept, o.new_whole);
    EXPECT_GT(o.killed, 10) << "most runs are killed before they end";
    expectNoLeftoversAfterACleanRun(tmp.path(), args);
}

TEST(KillTest, RecordReplacingARecordingLeavesTheOldOneOrTheNewOneWhole) {
    test::TempDir tmp;
    test::writeRandomRecording(tmp / "source", 20, 160, 120);
    test::writeRandomRecording(tmp / "target", 3, 32, 24);
    const std::vector<std::string> args = {
        "record", "--source", "replay:" + (tmp / "source").string(), "--out", (tmp / "target").string(), "--force"};
    const Outcomes o = killRepeatedly(tmp.path(), args, 3, 20, 900);
    std::printf("record: %d of 50 runs killed; old kept %d, new whole %d\n", o.killed, o.old_kept, o.new_whole);
    EXPECT_GT(o.killed, 10) << "most runs are killed before they end";
    expectNoLeftoversAfterACleanRun(tmp.path(), args);
}
