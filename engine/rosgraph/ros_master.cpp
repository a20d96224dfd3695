// The ROS graph this process joins: one roscpp node per process (ros::init runs once), shared by
// dispatch (a trajectory to HIRO) and capture (camera topics in and out).
#include "rosgraph/ros_master.h"

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <mutex>

#include <fcntl.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <ros/ros.h>

#include "core/errors.h"
#include "core/format.h"

namespace grasp::rosgraph {
namespace {

using Clock = std::chrono::steady_clock;

std::string withoutTrailingSlash(std::string s) {
    while (!s.empty() && s.back() == '/') s.pop_back();
    return s;
}

/// "http://HOST:PORT[/]" -> host, port; false when it is not of that form.
bool parseMasterUri(const std::string& uri, std::string& host, std::string& port) {
    const std::string scheme = "http://";
    if (uri.rfind(scheme, 0) != 0) return false;
    const std::string rest = withoutTrailingSlash(uri.substr(scheme.size()));
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == rest.size()) return false;
    host = rest.substr(0, colon);
    port = rest.substr(colon + 1);
    for (char c : port)
        if (c < '0' || c > '9') return false;
    if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
    return host.find('/') == std::string::npos;
}

int remainingMs(Clock::time_point deadline) {
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    return ms > 0 ? static_cast<int>(ms) : 0;
}

/// One XML-RPC call over a fresh connection, bounded by `deadline`. Returns the HTTP response, or
/// no value with the reason.
std::optional<std::string> xmlRpcCall(const std::string& host, const std::string& port, const std::string& body,
                                      Clock::time_point deadline, std::string& why) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* found = nullptr;
    if (const int rc = ::getaddrinfo(host.c_str(), port.c_str(), &hints, &found); rc != 0) {
        why = "cannot resolve " + host + ": " + ::gai_strerror(rc);
        return std::nullopt;
    }
    int fd = -1;
    why = "no address for " + host;
    for (addrinfo* a = found; a && fd < 0; a = a->ai_next) {
        fd = ::socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, a->ai_protocol);
        if (fd < 0) continue;
        int err = 0;
        if (::connect(fd, a->ai_addr, a->ai_addrlen) != 0) {
            err = errno;
            if (err == EINPROGRESS) {
                pollfd p{fd, POLLOUT, 0};
                const int n = ::poll(&p, 1, remainingMs(deadline));
                socklen_t len = sizeof err;
                if (n <= 0) err = ETIMEDOUT;
                else ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
            }
        }
        if (err != 0) {
            why = err == ETIMEDOUT ? std::string("no connection within the timeout") : std::string(std::strerror(err));
            ::close(fd);
            fd = -1;
        }
    }
    ::freeaddrinfo(found);
    if (fd < 0) return std::nullopt;

    const std::string request = "POST /RPC2 HTTP/1.0\r\nHost: " + host + ":" + port +
                                "\r\nUser-Agent: grasp-studio\r\nContent-Type: text/xml\r\nContent-Length: " +
                                std::to_string(body.size()) + "\r\n\r\n" + body;
    std::size_t sent = 0;
    std::string response;
    bool ok = true;
    auto stop = [&](const std::string& reason) {
        ok = false;
        why = reason;
    };
    while (ok && sent < request.size()) {
        pollfd p{fd, POLLOUT, 0};
        if (::poll(&p, 1, remainingMs(deadline)) <= 0) {
            stop("no answer within the timeout");
            break;
        }
        const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
        if (n > 0) sent += static_cast<std::size_t>(n);
        else if (n < 0 && errno != EAGAIN && errno != EINTR) stop(std::strerror(errno));
    }
    while (ok) {
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, remainingMs(deadline)) <= 0) {
            stop("no answer within the timeout");
            break;
        }
        char buf[4096];
        const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
        if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
        if (n < 0) stop(std::strerror(errno));
        if (n <= 0) break;  // the server closed the connection: the response is whole
        response.append(buf, static_cast<std::size_t>(n));
        if (response.find("</methodResponse>") != std::string::npos) break;
    }
    ::close(fd);
    if (!ok) return std::nullopt;
    if (response.rfind("HTTP/1.", 0) != 0 || response.find("</methodResponse>") == std::string::npos) {
        why = "the answer is not an XML-RPC response";
        return std::nullopt;
    }
    return response;
}

/// ros::init once per process, for the master `uri`.
void ensureRosInit(const std::string& uri, double master_timeout_s) {
    static std::mutex mutex;
    std::lock_guard<std::mutex> lock(mutex);
    if (ros::isInitialized()) {
        if (withoutTrailingSlash(ros::master::getURI()) != withoutTrailingSlash(uri))
            throw UnavailableError("ros: this process already talks to the master at " + ros::master::getURI() +
                                   "; it cannot switch to " + uri + " (ros::init runs once per process)");
        return;
    }
    const ros::M_string remappings{{"__master", uri}};
    ros::init(remappings, "grasp_studio",
              ros::init_options::NoSigintHandler | ros::init_options::AnonymousName | ros::init_options::NoRosout);
    // Calls to the master give up after this instead of retrying for ever.
    ros::master::setRetryTimeout(ros::WallDuration(master_timeout_s));
    // roscpp's threads must stop before its statics are destroyed at exit.
    std::atexit([] {
        if (ros::isStarted()) ros::shutdown();
    });
}

}  // namespace

Outcome<int> rosMasterPid(const std::string& uri, double timeout_s) {
    std::string host, port, reason;
    if (!parseMasterUri(uri, host, port))
        return Outcome<int>::none("'" + uri + "' is not of the form http://HOST:PORT");
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(timeout_s > 0 ? timeout_s : 0.0));
    const std::string body =
        "<?xml version=\"1.0\"?>\n<methodCall><methodName>getPid</methodName><params><param><value><string>"
        "/grasp_studio_probe</string></value></param></params></methodCall>\n";
    const auto response = xmlRpcCall(host, port, body, deadline, reason);
    if (!response) return Outcome<int>::none(reason);
    // The answer is [code, statusMessage, pid]: the last integer in it.
    int pid = -1;
    for (const char* tag : {"<int>", "<i4>"}) {
        const auto at = response->rfind(tag);
        if (at != std::string::npos) pid = std::max(pid, std::atoi(response->c_str() + at + std::strlen(tag)));
    }
    if (pid <= 0) return Outcome<int>::none("the answer to getPid has no process id");
    return pid;
}

std::string joinRosGraph(const std::string& master_uri, double master_timeout_s) {
    std::string uri = master_uri;
    if (uri.empty()) {
        const char* env = std::getenv("ROS_MASTER_URI");
        if (!env || !*env)
            throw UnavailableError("ros: ROS_MASTER_URI is not set (e.g. export ROS_MASTER_URI=http://hiro-pc:11311)");
        uri = env;
    }
    if (const Outcome<int> master = rosMasterPid(uri, master_timeout_s); !master)
        throw UnavailableError("ros: the ROS master at " + uri + " does not answer within " +
                               formatText("%.1f", master_timeout_s) + " s (" + master.reason() +
                               "); is roscore running?");
    ensureRosInit(uri, master_timeout_s);
    return uri;
}

}  // namespace grasp::rosgraph
