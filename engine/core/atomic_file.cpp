#include "core/atomic_file.h"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/errors.h"

namespace fs = std::filesystem;

namespace grasp {

namespace {

[[noreturn]] void ioFail(const fs::path& p, const std::string& what, int err) {
    throw InputError(p.string() + ": cannot " + what + ": " + std::strerror(err));
}

// Writes all of `contents` to `fd` and syncs it; returns 0 or the errno of the first failure.
int writeAllAndSync(int fd, const std::string& contents) {
    std::size_t done = 0;
    while (done < contents.size()) {
        const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) return errno;
        done += static_cast<std::size_t>(n);
    }
    return ::fsync(fd) == 0 ? 0 : errno;
}

}  // namespace

void syncFolder(const fs::path& dir) {
    const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;  // the rename is done; only its durability is less certain
    ::fsync(fd);
    ::close(fd);
}

void writeFileSynced(const fs::path& path, const std::string& contents, mode_t mode) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
    if (fd < 0) ioFail(path, "create the file", errno);
    // O_CREAT's mode is masked by the umask; a script written here must be executable.
    int err = ::fchmod(fd, mode) == 0 ? 0 : errno;
    if (!err) err = writeAllAndSync(fd, contents);
    if (::close(fd) != 0 && err == 0) ioFail(path, "write the file", errno);
    if (err) ioFail(path, "write the file", err);
}

void writeFileAtomic(const fs::path& path, const std::string& contents, mode_t mode) {
    const fs::path dir = path.parent_path();
    std::string temp = (dir / ("." + path.filename().string() + ".tmp-XXXXXX")).string();
    const int fd = ::mkstemp(temp.data());
    if (fd < 0) ioFail(path, "create a temporary file beside it", errno);
    int err = ::fchmod(fd, mode) == 0 ? 0 : errno;
    if (!err) err = writeAllAndSync(fd, contents);
    if (::close(fd) != 0 && !err) err = errno;
    if (!err && ::rename(temp.c_str(), path.c_str()) != 0) err = errno;
    if (err) {
        ::unlink(temp.c_str());
        ioFail(path, "write the file", err);
    }
    syncFolder(dir);
}

}  // namespace grasp
