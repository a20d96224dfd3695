// Reading JSON documents with errors that name the file and the field.
#pragma once

#include <filesystem>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

namespace grasp {

/// Parses a JSON file. Throws InputError naming the file when it is missing or not valid JSON.
nlohmann::json readJsonFile(const std::filesystem::path& path);

/// Writes `doc` to `path` atomically (writeFileAtomic): a reader, or a crash, never sees half a
/// file. Throws InputError naming the file when it cannot be written.
void writeJsonFileAtomic(const std::filesystem::path& path, const nlohmann::json& doc);

/// Looks up `doc[key]` and checks its type; the error names `file` and the dotted `where.key`.
class JsonReader {
public:
    JsonReader(const nlohmann::json& doc, std::string file, std::string where = "");

    const nlohmann::json& field(const std::string& key) const;  // throws when missing
    bool has(const std::string& key) const;
    std::string string(const std::string& key) const;
    double number(const std::string& key) const;
    int integer(const std::string& key) const;
    Eigen::Vector3d vector3(const std::string& key) const;
    /// A quaternion written [w, x, y, z]; throws when it is not unit length within `tolerance`.
    Eigen::Quaterniond unitQuaternion(const std::string& key, double tolerance = 1e-3) const;
    /// A pose {position [x,y,z] m, rotation [w,x,y,z]}.
    Eigen::Isometry3d pose(const std::string& key) const;
    JsonReader child(const std::string& key) const;

    /// Checks that the document's "format" and "version" fields are what this reader understands.
    void expectFormat(const std::string& format, int max_version) const;

    [[noreturn]] void fail(const std::string& key, const std::string& problem) const;

private:
    const nlohmann::json& doc_;
    std::string file_;
    std::string where_;
};

/// {position, rotation [w,x,y,z]} as written in every file of interfaces.md.
nlohmann::json poseToJson(const Eigen::Isometry3d& X);

}  // namespace grasp
