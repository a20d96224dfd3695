#include "core/staged_folder.h"

#include <array>
#include <cerrno>
#include <csignal>

#include <fcntl.h>
#include <stdio.h>  // renameat2
#include <unistd.h>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace fs = std::filesystem;

namespace grasp {

namespace {

// Everything written under `dir` on disk: one syncfs for the files, then every folder's entries.
void syncFolderTree(const fs::path& dir) {
    const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return;
    ::syncfs(fd);
    ::close(fd);
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec))
        if (it->is_directory(ec)) syncFolder(it->path());
    syncFolder(dir);
}

// Staging folders of writers that were killed (.NAME.partial-PID, .NAME.old-PID of a process that
// is gone): nobody will finish them, so the next writer of NAME removes them.
void removeStaleFolders(const fs::path& parent, const std::string& name) {
    const std::array<std::string, 2> prefixes = {"." + name + ".partial-", "." + name + ".old-"};
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(parent, ec)) {
        const std::string file = e.path().filename().string();
        for (const std::string& prefix : prefixes) {
            if (file.rfind(prefix, 0) != 0) continue;
            const std::string pid_text = file.substr(prefix.size());
            if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
            const pid_t pid = static_cast<pid_t>(std::stol(pid_text));
            if (pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH) fs::remove_all(e.path(), ec);
        }
    }
}

}  // namespace

StagedFolder::StagedFolder(fs::path target, std::string what) : target_(std::move(target)), what_(std::move(what)) {
    if (target_.filename().empty()) target_ = target_.parent_path();
    const fs::path parent = target_.has_parent_path() ? target_.parent_path() : fs::path(".");
    std::error_code ec;
    fs::create_directories(parent, ec);
    removeStaleFolders(parent, target_.filename().string());
    staging_ = parent / ("." + target_.filename().string() + ".partial-" + std::to_string(::getpid()));
    fs::remove_all(staging_, ec);
    if (!fs::create_directories(staging_, ec))
        throw InputError(staging_.string() + ": cannot create the " + what_ + "'s temporary folder (" + ec.message() +
                         ")");
}

StagedFolder::~StagedFolder() {
    if (committed_) return;
    std::error_code ec;
    fs::remove_all(staging_, ec);
}

void StagedFolder::commit() {
    if (committed_) return;
    // On disk before it gets its name: a power cut after the rename must not leave empty files.
    syncFolderTree(staging_);
    std::error_code ec;
    if (fs::exists(target_)) {
        if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
            // A file system without the exchange: the old one aside, the new one in, the old one back on failure.
            const fs::path old = target_.parent_path() /
                                 ("." + target_.filename().string() + ".old-" + std::to_string(::getpid()));
            fs::remove_all(old, ec);
            fs::rename(target_, old, ec);
            if (ec)
                throw InputError(target_.string() + ": cannot move the existing " + what_ + " aside (" + ec.message() +
                                 ")");
            fs::rename(staging_, target_, ec);
            if (ec) {
                fs::rename(old, target_);
                throw InputError(target_.string() + ": cannot move the new " + what_ + " into place (" + ec.message() +
                                 ")");
            }
            fs::remove_all(old, ec);
        } else {
            fs::remove_all(staging_, ec);  // now the old one
        }
    } else {
        fs::rename(staging_, target_, ec);
        if (ec)
            throw InputError(target_.string() + ": cannot move the new " + what_ + " into place (" + ec.message() +
                             ")");
    }
    syncFolder(target_.parent_path());
    committed_ = true;
}

}  // namespace grasp
