#include "core/json_fields.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace grasp {

nlohmann::json readJsonFile(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path.string() + ": cannot open file");
    try {
        return nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
        // parse_error, and out_of_range for a number too large for a double (1e999).
        throw InputError(path.string() + ": not valid JSON (" + e.what() + ")");
    }
}

void writeJsonFileAtomic(const std::filesystem::path& path, const nlohmann::json& doc) {
    writeFileAtomic(path, doc.dump(2) + "\n");
}

JsonReader::JsonReader(const nlohmann::json& doc, std::string file, std::string where)
    : doc_(doc), file_(std::move(file)), where_(std::move(where)) {}

void JsonReader::fail(const std::string& key, const std::string& problem) const {
    const std::string name = where_.empty() ? key : where_ + "." + key;
    throw InputError(file_ + ": field '" + name + "' " + problem);
}

bool JsonReader::has(const std::string& key) const { return doc_.is_object() && doc_.contains(key); }

const nlohmann::json& JsonReader::field(const std::string& key) const {
    if (!doc_.is_object()) fail(key, "cannot be read: the enclosing value is not an object");
    auto it = doc_.find(key);
    if (it == doc_.end()) fail(key, "is missing");
    return *it;
}

std::string JsonReader::string(const std::string& key) const {
    const auto& v = field(key);
    if (!v.is_string()) fail(key, "must be a string");
    return v.get<std::string>();
}

double JsonReader::number(const std::string& key) const {
    const auto& v = field(key);
    if (!v.is_number()) fail(key, "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(key, "must be finite");
    return d;
}

int JsonReader::integer(const std::string& key) const {
    const auto& v = field(key);
    if (!v.is_number_integer()) fail(key, "must be an integer");
    return v.get<int>();
}

Eigen::Vector3d JsonReader::vector3(const std::string& key) const {
    const auto& v = field(key);
    if (!v.is_array() || v.size() != 3) fail(key, "must be an array of 3 numbers");
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
        if (!v[i].is_number()) fail(key, "must be an array of 3 numbers");
        out[i] = v[i].get<double>();
        if (!std::isfinite(out[i])) fail(key, "must hold finite numbers");
    }
    return out;
}

Eigen::Quaterniond JsonReader::unitQuaternion(const std::string& key, double tolerance) const {
    const auto& v = field(key);
    if (!v.is_array() || v.size() != 4) fail(key, "must be a quaternion [w, x, y, z]");
    double q[4];
    for (int i = 0; i < 4; ++i) {
        if (!v[i].is_number()) fail(key, "must be a quaternion [w, x, y, z] of numbers");
        q[i] = v[i].get<double>();
    }
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!std::isfinite(norm) || std::abs(norm - 1.0) > tolerance) {
        std::ostringstream msg;
        msg << "is not a unit quaternion (norm " << norm << ")";
        fail(key, msg.str());
    }
    return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
}

Eigen::Isometry3d JsonReader::pose(const std::string& key) const {
    JsonReader sub = child(key);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = sub.unitQuaternion("rotation").toRotationMatrix();
    X.translation() = sub.vector3("position");
    return X;
}

JsonReader JsonReader::child(const std::string& key) const {
    const auto& v = field(key);
    if (!v.is_object()) fail(key, "must be an object");
    return JsonReader(v, file_, where_.empty() ? key : where_ + "." + key);
}

void JsonReader::expectFormat(const std::string& format, int max_version) const {
    if (string("format") != format) fail("format", "must be \"" + format + "\"");
    const int version = integer("version");
    if (version < 1 || version > max_version)
        fail("version",
             "is " + std::to_string(version) + "; this build reads versions 1.." + std::to_string(max_version));
}

nlohmann::json poseToJson(const Eigen::Isometry3d& X) {
    const Eigen::Quaterniond q(X.linear());
    const Eigen::Vector3d p = X.translation();
    return {{"position", {p.x(), p.y(), p.z()}}, {"rotation", {q.w(), q.x(), q.y(), q.z()}}};
}

}  // namespace grasp
