// The command line: help for the program and each subcommand, usage errors exit 2.
#include <array>
#include <cstdio>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/cli_runner.h"
#include "support/random_recording.h"
#include "support/temp_dir.h"

using grasp::test::CliResult;
using grasp::test::runCli;

TEST(Cli, HelpDescribesEverySubcommand) {
    const CliResult top = runCli("--help");
    EXPECT_EQ(top.exit_code, 0);
    for (const char* sub : {"headless", "validate", "prepare", "--project"})
        EXPECT_NE(top.output.find(sub), std::string::npos) << sub << " missing from:\n" << top.output;
    const CliResult headless = runCli("headless --help");
    EXPECT_EQ(headless.exit_code, 0);
    EXPECT_NE(headless.output.find("--script"), std::string::npos);
    EXPECT_NE(headless.output.find("--out"), std::string::npos);
    EXPECT_NE(runCli("validate --help").output.find("REC"), std::string::npos);
    EXPECT_NE(runCli("prepare --help").output.find("--force"), std::string::npos);
}

TEST(Cli, UsageErrorsExitTwo) {
    EXPECT_EQ(runCli("headless").exit_code, 2) << "missing --script";
    EXPECT_EQ(runCli("no-such-command").exit_code, 2);
    EXPECT_EQ(runCli("validate").exit_code, 2);
}

TEST(Cli, WindowWithoutDisplaySaysWhatWorks) {
    const CliResult r = runCli("--project " GRASP_SOURCE_DIR "/projects/demo");
    // Under CI there is no display: the window cannot open, and the message says EGL would.
    if (getenv("DISPLAY")) GTEST_SKIP() << "a display is present";
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.output.find("available: egl"), std::string::npos) << r.output;
}

// In a log file (stderr not a terminal) progress is a line at each tenth of the work, not one
// endless line of carriage returns.
TEST(Cli, ProgressOffATerminalIsALinePerTenth) {
    grasp::test::TempDir tmp;
    grasp::test::writeRandomRecording(tmp / "rec", 40);
    const CliResult r = runCli("validate " + (tmp / "rec").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(r.output.find('\r'), std::string::npos) << r.output;
    std::vector<std::string> progress;
    std::istringstream lines(r.output);
    for (std::string line; std::getline(lines, line);)
        if (line.rfind("validating: ", 0) == 0) progress.push_back(line);
    ASSERT_FALSE(progress.empty()) << r.output;
    EXPECT_LE(progress.size(), 11u) << r.output;
    EXPECT_GE(progress.size(), 10u) << r.output;
    EXPECT_EQ(progress.back(), "validating: 40/40");
}

namespace {

// The inodes of the sockets process `pid` holds open.
std::set<std::string> socketInodes(pid_t pid) {
    std::set<std::string> inodes;
    std::error_code ec;
    for (const auto& fd : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/fd", ec)) {
        const std::string target = std::filesystem::read_symlink(fd.path(), ec).string();
        if (target.rfind("socket:[", 0) == 0) inodes.insert(target.substr(8, target.size() - 9));
    }
    return inodes;
}

// Lines of /proc/PID/net/{tcp,tcp6,udp,udp6} for sockets of `inodes` that listen (TCP state 0A) or
// are bound to receive (UDP, state 07).
std::vector<std::string> listening(pid_t pid, const std::set<std::string>& inodes) {
    std::vector<std::string> found;
    for (const char* table : {"tcp", "tcp6", "udp", "udp6"}) {
        std::ifstream in("/proc/" + std::to_string(pid) + "/net/" + table);
        std::string line;
        std::getline(in, line);  // the header
        while (std::getline(in, line)) {
            std::istringstream fields(line);
            std::string slot, local, remote, state, queues, timer, retransmits, uid, timeout, inode;
            fields >> slot >> local >> remote >> state >> queues >> timer >> retransmits >> uid >> timeout >> inode;
            const bool listens = std::string(table).rfind("tcp", 0) == 0 ? state == "0A" : state == "07";
            if (listens && inodes.count(inode)) found.push_back(std::string(table) + " " + local);
        }
    }
    return found;
}

}  // namespace

// Exposure: nothing in a studio session listens on a network port. A headless session (a recording
// opened, every panel shown, an observation) is watched from outside while it runs.
TEST(Exposure, AStudioSessionListensOnNoPort) {
    grasp::test::TempDir tmp;
    grasp::test::writeRandomRecording(tmp / "rec", 20);
    std::ofstream(tmp / "script.json") << R"({"format": "grasp-studio-script", "version": 1,
      "window": {"width": 640, "height": 400}, "actions": [
        {"do": "open_recording", "path": "rec"}, {"do": "go_to_frame", "frame": 10},
        {"do": "select_panel", "panel": "observation"}, {"do": "observe"},
        {"do": "select_panel", "panel": "database"}, {"do": "select_panel", "panel": "record"},
        {"do": "select_panel", "panel": "mapping"}, {"do": "select_panel", "panel": "dispatch"},
        {"do": "wait_frames", "frames": 60}, {"do": "screenshot", "path": "end.png"}]})";
    const pid_t pid = ::fork();
    if (pid == 0) {
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, 1), ::dup2(null, 2);
        const std::string script = (tmp / "script.json").string(), out = (tmp / "out").string();
        ::execl(GRASP_STUDIO_EXE, GRASP_STUDIO_EXE, "headless", "--script", script.c_str(), "--out", out.c_str(),
                static_cast<char*>(nullptr));
        ::_exit(127);
    }
    ASSERT_GT(pid, 0);
    std::vector<std::string> seen;
    int samples = 0, status = 0;
    while (::waitpid(pid, &status, WNOHANG) == 0) {
        for (const std::string& s : listening(pid, socketInodes(pid))) seen.push_back(s);
        ++samples;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_TRUE(WIFEXITED(status)) << "the session did not end by itself";
    EXPECT_GT(samples, 5) << "the session was watched while it ran";
    EXPECT_TRUE(seen.empty()) << "listening: " << seen.front();
}
