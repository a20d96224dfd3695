#include "project/project.h"

#include "core/errors.h"
#include "core/json_fields.h"

namespace fs = std::filesystem;

namespace grasp::project {

namespace {

// Whether `path` (absolute, normalised) is `dir` or lies under it, component by component.
bool isUnder(const fs::path& path, const fs::path& dir) {
    auto p = path.begin();
    for (auto d = dir.begin(); d != dir.end(); ++d, ++p) {
        if (d->empty()) continue;  // the trailing separator of "dir/"
        if (p == path.end() || *p != *d) return false;
    }
    return true;
}

}  // namespace

fs::path resolveInProject(const fs::path& project_dir, const std::string& relative, const std::string& file,
                          const std::string& field) {
    const std::string where = file + ": " + field + " '" + relative + "'";
    if (relative.empty()) throw InputError(where + " is empty");
    if (fs::path(relative).is_absolute())
        throw InputError(where + " is absolute; paths in a project are relative to its folder");
    const fs::path dir = fs::absolute(project_dir).lexically_normal();
    const fs::path resolved = (dir / relative).lexically_normal();
    if (!isUnder(resolved, dir)) throw InputError(where + " leads outside the project folder " + dir.string());
    // A link inside the folder may still lead out: what it reaches must be inside too.
    std::error_code ec;
    const fs::path real_dir = fs::weakly_canonical(dir, ec);
    const fs::path real = ec ? resolved : fs::weakly_canonical(resolved, ec);
    if (!ec && !isUnder(real, real_dir))
        throw InputError(where + " leads outside the project folder " + dir.string() + " through a link (to " +
                         real.string() + ")");
    return resolved;
}

Project Project::load(const fs::path& dir_or_file) {
    const fs::path file = fs::is_directory(dir_or_file) ? dir_or_file / "project.json" : dir_or_file;
    const nlohmann::json doc = readJsonFile(file);
    const JsonReader r(doc, file.string());
    r.expectFormat(kProjectFormat, kProjectVersion);

    Project p;
    p.document = doc;
    p.dir = fs::absolute(file).parent_path().lexically_normal();
    p.name = r.string("name");
    // The name becomes a folder name (out/teach/NAME): one plain component.
    if (p.name.empty() || p.name == "." || p.name == ".." || p.name.find_first_of("/\\") != std::string::npos)
        r.fail("name", "'" + p.name + "' must be a plain name, without '/', '\\' or '..'");
    const auto& recordings = r.field("recordings");
    if (!recordings.is_array()) r.fail("recordings", "must be an array");
    for (size_t i = 0; i < recordings.size(); ++i) {
        const JsonReader e(recordings[i], file.string(), "recordings[" + std::to_string(i) + "]");
        RecordingEntry entry;
        entry.name = e.string("name");
        if (p.find(entry.name)) e.fail("name", "'" + entry.name + "' is listed twice");
        entry.path = resolveInProject(p.dir, e.string("path"), file.string(),
                                      "recordings[" + std::to_string(i) + "].path");
        if (e.has("generator")) entry.generator = e.field("generator");
        p.recordings.push_back(std::move(entry));
    }
    p.database = resolveInProject(p.dir, r.has("database") ? r.string("database") : "hand_poses.sqlite",
                                  file.string(), "database");
    if (r.has("settings")) {
        const JsonReader s = r.child("settings");
        if (s.has("work_area_W")) {
            const JsonReader w = s.child("work_area_W");
            p.work_area.min_W = w.vector3("min");
            p.work_area.max_W = w.vector3("max");
            if ((p.work_area.max_W.array() <= p.work_area.min_W.array()).any())
                w.fail("max", "must exceed min on every axis");
        }
    }
    return p;
}

void Project::addRecording(const std::string& name, const std::string& relative_path, const nlohmann::json& generator) {
    if (name.empty()) throw InputError("a recording needs a name");
    if (find(name))
        throw InputError((dir / "project.json").string() + ": a recording named '" + name + "' exists already");
    const fs::path resolved = resolveInProject(dir, relative_path, (dir / "project.json").string(), "path");
    nlohmann::json updated = document;
    nlohmann::json entry = {{"name", name}, {"path", relative_path}};
    if (!generator.is_null()) entry["generator"] = generator;
    updated["recordings"].push_back(entry);
    writeJsonFileAtomic(dir / "project.json", updated);
    document = std::move(updated);
    recordings.push_back({name, resolved, generator});
}

const RecordingEntry* Project::find(const std::string& name) const {
    for (const auto& e : recordings)
        if (e.name == name) return &e;
    return nullptr;
}

}  // namespace grasp::project
