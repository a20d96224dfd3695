#include "project/project.h"

#include "core/errors.h"
#include "core/json_fields.h"

namespace fs = std::filesystem;

namespace grasp::project {

Project Project::load(const fs::path& dir_or_file) {
    const fs::path file = fs::is_directory(dir_or_file) ? dir_or_file / "project.json" : dir_or_file;
    const nlohmann::json doc = readJsonFile(file);
    const JsonReader r(doc, file.string());
    r.expectFormat(kProjectFormat, kProjectVersion);

    Project p;
    p.document = doc;
    p.dir = fs::absolute(file).parent_path().lexically_normal();
    p.name = r.string("name");
    const auto& recordings = r.field("recordings");
    if (!recordings.is_array()) r.fail("recordings", "must be an array");
    for (size_t i = 0; i < recordings.size(); ++i) {
        const JsonReader e(recordings[i], file.string(), "recordings[" + std::to_string(i) + "]");
        RecordingEntry entry;
        entry.name = e.string("name");
        if (p.find(entry.name)) e.fail("name", "'" + entry.name + "' is listed twice");
        entry.path = (p.dir / e.string("path")).lexically_normal();
        if (e.has("generator")) entry.generator = e.field("generator");
        p.recordings.push_back(std::move(entry));
    }
    p.database = (p.dir / (r.has("database") ? r.string("database") : "hand_poses.sqlite")).lexically_normal();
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
    nlohmann::json updated = document;
    nlohmann::json entry = {{"name", name}, {"path", relative_path}};
    if (!generator.is_null()) entry["generator"] = generator;
    updated["recordings"].push_back(entry);
    writeJsonFileAtomic(dir / "project.json", updated);
    document = std::move(updated);
    recordings.push_back({name, (dir / relative_path).lexically_normal(), generator});
}

const RecordingEntry* Project::find(const std::string& name) const {
    for (const auto& e : recordings)
        if (e.name == name) return &e;
    return nullptr;
}

}  // namespace grasp::project
