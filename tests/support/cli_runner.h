// Runs build/grasp-studio with arguments and collects its exit code and output (stdout + stderr).
#pragma once

#include <array>
#include <cstdio>
#include <string>

#include <sys/wait.h>

namespace grasp::test {

struct CliResult {
    int exit_code;
    std::string output;
};

/// `prefix` goes before the program (e.g. "prlimit --fsize=0 ").
inline CliResult runCli(const std::string& args, const std::string& prefix = "") {
    const std::string cmd = prefix + std::string(GRASP_STUDIO_EXE) + " " + args + " 2>&1";
    FILE* pipe = popen(cmd.c_str(), "r");
    std::string out;
    std::array<char, 512> buf;
    while (pipe && fgets(buf.data(), buf.size(), pipe)) out += buf.data();
    const int status = pipe ? pclose(pipe) : -1;
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace grasp::test
