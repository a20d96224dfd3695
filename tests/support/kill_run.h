// Runs grasp-studio and kills it with SIGKILL at a chosen moment, for the kill tests: what a crash
// or a power cut leaves must always be the old file or the new one, whole.
#pragma once

#include <chrono>
#include <csignal>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace grasp::test {

/// Runs grasp-studio with `args` (output to /dev/null), killed after `kill_after_ms` unless it ended
/// before; true when it was killed.
inline bool runAndKill(const std::vector<std::string>& args, int kill_after_ms) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        std::vector<char*> argv{const_cast<char*>(GRASP_STUDIO_EXE)};
        for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
        argv.push_back(nullptr);
        const int null = ::open("/dev/null", O_WRONLY);
        ::dup2(null, 1), ::dup2(null, 2);
        ::execv(GRASP_STUDIO_EXE, argv.data());
        ::_exit(127);
    }
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(kill_after_ms);
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
        if (::waitpid(pid, &status, WNOHANG) == pid) return false;
        ::usleep(200);
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
    return WIFSIGNALED(status);
}

/// How long a run of grasp-studio with `args` takes to its end, milliseconds.
inline int cleanRunMs(const std::vector<std::string>& args) {
    const auto t0 = std::chrono::steady_clock::now();
    runAndKill(args, 10 * 60 * 1000);
    return static_cast<int>(
        std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0).count());
}

}  // namespace grasp::test
