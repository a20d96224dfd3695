// A studio project: a folder with project.json listing its recordings, its hand-pose database and
// its settings. Paths in the file are relative to the project folder.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace grasp::project {

inline constexpr const char* kProjectFormat = "grasp-studio-project";
inline constexpr int kProjectVersion = 1;

struct RecordingEntry {
    std::string name;
    std::filesystem::path path;  ///< absolute
    /// How to make the recording when it is absent (e.g. {"kind": "tabletop-demo", ...}); null if it
    /// must come from elsewhere.
    nlohmann::json generator;
};

/// The work area: an axis-aligned box in W, metres; perception ignores everything outside it.
struct WorkArea {
    Eigen::Vector3d min_W{0.15, -0.45, -0.15};
    Eigen::Vector3d max_W{0.85, 0.45, 0.40};
};

/// `relative` (a path a project file names) resolved in `project_dir`. Throws InputError naming
/// `file` and `field` for a path that is empty, absolute, or leads outside the folder (by '..' or
/// through a link): a project received from someone else must not read or write elsewhere.
std::filesystem::path resolveInProject(const std::filesystem::path& project_dir, const std::string& relative,
                                       const std::string& file, const std::string& field);

struct Project {
    std::filesystem::path dir;  ///< absolute
    std::string name;
    std::vector<RecordingEntry> recordings;
    std::filesystem::path database;  ///< absolute; may not exist yet
    WorkArea work_area;

    /// Loads DIR/project.json (or a project.json path). Throws InputError naming the file and field,
    /// also for a path that leads outside the project folder (resolveInProject).
    static Project load(const std::filesystem::path& dir_or_file);
    /// The entry named `name`, or nullptr.
    const RecordingEntry* find(const std::string& name) const;
    /// Adds a recording (path relative to the project folder) and rewrites project.json atomically,
    /// keeping every field this build does not know. Throws InputError when the name is taken or
    /// the file cannot be written; the project is unchanged then.
    void addRecording(const std::string& name, const std::string& relative_path, const nlohmann::json& generator);

    nlohmann::json document;  ///< project.json as read, so rewriting it loses nothing
};

}  // namespace grasp::project
