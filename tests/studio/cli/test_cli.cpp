// The command line: help for the program and each subcommand, usage errors exit 2.
#include <array>
#include <cstdio>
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
