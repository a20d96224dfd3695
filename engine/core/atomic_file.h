// Files that are either the old version or the new one, whole, after a crash or a power cut: the
// new contents go to a temporary file beside the target, are synced to disk, and a rename puts
// them in place; the folder is synced so the rename itself survives. A failed write (a full disk,
// a file-size limit, a read-only folder) removes the temporary file and leaves the target as it was.
#pragma once

#include <filesystem>
#include <string>

#include <sys/types.h>

namespace grasp {

/// Replaces `path` with `contents` atomically (see above). Throws InputError naming the file and
/// the system's reason.
void writeFileAtomic(const std::filesystem::path& path, const std::string& contents, mode_t mode = 0644);

/// Syncs a folder's entries to disk (after a rename in it); a folder that cannot be opened is skipped.
void syncFolder(const std::filesystem::path& dir);

/// Writes `contents` to a new file `path` (created or truncated) and syncs it: for files inside a
/// temporary folder that is itself renamed into place. Throws InputError naming the file.
void writeFileSynced(const std::filesystem::path& path, const std::string& contents, mode_t mode = 0644);

}  // namespace grasp
