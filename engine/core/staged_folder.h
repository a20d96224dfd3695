// A folder written in full under a hidden name beside its target, then swapped in with one rename,
// so that at every instant the target is the old folder or the new one, whole, even when the writer
// is killed or the power fails (recordings, the teach report).
#pragma once

#include <filesystem>
#include <string>

namespace grasp {

class StagedFolder {
public:
    /// Prepares `target`'s staging folder, .NAME.partial-PID beside it, and removes the staging
    /// folders that killed writers of NAME left. `what` names the folder in errors ("recording").
    /// Throws InputError when the folder cannot be created.
    StagedFolder(std::filesystem::path target, std::string what);
    /// Removes the staging folder unless committed: a failed write leaves nothing behind.
    ~StagedFolder();
    StagedFolder(const StagedFolder&) = delete;
    StagedFolder& operator=(const StagedFolder&) = delete;

    /// Where to write.
    const std::filesystem::path& path() const { return staging_; }
    const std::filesystem::path& target() const { return target_; }
    bool committed() const { return committed_; }
    /// Syncs everything written, then puts it under the target's name: exchanged with an old
    /// folder in one step (RENAME_EXCHANGE) where there is one, which then goes. Throws InputError.
    void commit();

private:
    std::filesystem::path target_, staging_;
    std::string what_;
    bool committed_ = false;
};

}  // namespace grasp
