// A real `roscore` on a free loopback port, for tests that talk ROS (dispatch, capture).
#pragma once

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include <fcntl.h>
#include <netinet/in.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/outcome.h"
#include "rosgraph/ros_master.h"
#include "support/temp_dir.h"

namespace grasp::test {

inline std::string roscoreReadText(const std::filesystem::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A loopback port nothing listens on right now.
inline int roscoreFreePort() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    socklen_t len = sizeof a;
    if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0)
        return -1;
    const int port = ntohs(a.sin_port);
    ::close(fd);
    return port;
}

// A real `roscore -p PORT` in its own process group, with ROS_HOME and ROS_LOG_DIR in a temp dir.
// roscore starts rosmaster and rosout in sessions of their own and stops them on SIGINT; where it
// does not, stop() kills what is left of ours by the log folder on their command lines.
class Roscore {
public:
    ~Roscore() { stop(); }

    // Empty on success, else why it did not come up.
    std::string start() {
        port_ = roscoreFreePort();
        if (port_ <= 0) return "no free loopback port";
        uri_ = "http://127.0.0.1:" + std::to_string(port_);
        log_dir_ = home_.path() / "log";
        std::filesystem::create_directories(log_dir_);
        ::setenv("ROS_MASTER_URI", uri_.c_str(), 1);
        ::setenv("ROS_HOSTNAME", "127.0.0.1", 1);
        ::setenv("ROS_IP", "127.0.0.1", 1);
        ::setenv("ROS_HOME", home_.path().c_str(), 1);
        ::setenv("ROS_LOG_DIR", log_dir_.c_str(), 1);
        const std::string out = (home_.path() / "roscore.out").string();
        const pid_t parent = ::getpid();
        pid_ = ::fork();
        if (pid_ == 0) {
            ::setpgid(0, 0);
            // Should this test process die without its teardown (a crash), roscore is told to stop.
            ::prctl(PR_SET_PDEATHSIG, SIGINT);
            if (::getppid() != parent) ::_exit(1);
            const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            if (fd >= 0) ::dup2(fd, 1), ::dup2(fd, 2);
            const std::string port = std::to_string(port_);
            ::execlp("roscore", "roscore", "-p", port.c_str(), static_cast<char*>(nullptr));
            ::_exit(127);
        }
        if (pid_ < 0) return "fork failed";
        ::setpgid(pid_, pid_);
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        std::string why;
        while (std::chrono::steady_clock::now() < deadline) {
            int status = 0;
            if (::waitpid(pid_, &status, WNOHANG) == pid_) {
                pid_ = -1;
                return "roscore exited: " + roscoreReadText(out);
            }
            const Outcome<int> master = rosgraph::rosMasterPid(uri_, 1.0);
            if (master) return "";
            why = master.reason();
            std::this_thread::sleep_for(std::chrono::milliseconds(200));
        }
        return "the master at " + uri_ + " did not answer within 60 s (" + why + "): " + roscoreReadText(out);
    }

    void stop() {
        if (pid_ > 0) {
            ::kill(-pid_, SIGINT);
            int status = 0;
            bool gone = false;
            for (int i = 0; i < 150 && !gone; ++i) {
                gone = ::waitpid(pid_, &status, WNOHANG) == pid_;
                if (!gone) std::this_thread::sleep_for(std::chrono::milliseconds(100));
            }
            if (!gone) {
                ::kill(-pid_, SIGKILL);
                ::waitpid(pid_, &status, 0);
            }
            pid_ = -1;
        }
        killStragglers();
    }

    const std::string& uri() const { return uri_; }
    const std::filesystem::path& home() const { return home_.path(); }

private:
    // rosmaster and rosout left behind (only when roscore was killed): ours carry log_dir_ in argv.
    void killStragglers() {
        if (log_dir_.empty()) return;
        std::error_code ec;
        for (const auto& entry : std::filesystem::directory_iterator("/proc", ec)) {
            const std::string name = entry.path().filename().string();
            if (name.find_first_not_of("0123456789") != std::string::npos) continue;
            std::string cmdline = roscoreReadText(entry.path() / "cmdline");
            if (cmdline.find(log_dir_.string()) != std::string::npos) ::kill(std::stoi(name), SIGKILL);
        }
    }

    TempDir home_{"grasp-roscore"};
    std::filesystem::path log_dir_;
    int port_ = -1;
    pid_t pid_ = -1;
    std::string uri_;
};

}  // namespace grasp::test
