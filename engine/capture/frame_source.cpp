#include "capture/frame_source.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "core/errors.h"
#include "core/format.h"

namespace fs = std::filesystem;

namespace grasp::capture {

namespace {

// "a,b,c" as numbers; NaN for a part that is not wholly a number.
std::vector<double> commaNumbers(const std::string& text) {
    std::vector<double> values;
    std::stringstream in(text);
    for (std::string part; std::getline(in, part, ',');) {
        try {
            size_t used = 0;
            const double v = std::stod(part, &used);
            values.push_back(used == part.size() ? v : NAN);
        } catch (const std::exception&) {
            values.push_back(NAN);
        }
    }
    return values;
}

}  // namespace

GivenIntrinsics parseIntrinsics(const std::string& text, const std::string& what) {
    const std::vector<double> values = commaNumbers(text);
    if (values.size() != 4) throw InputError(what + " '" + text + "' must be four numbers fx,fy,cx,cy");
    for (double v : values)
        if (!std::isfinite(v) || v < 0) throw InputError(what + " '" + text + "': each number must be finite and >= 0");
    if (values[0] <= 0 || values[1] <= 0) throw InputError(what + " '" + text + "': fx and fy must be positive");
    return {values[0], values[1], values[2], values[3], true};
}

void requireFittingIntrinsics(const rgbd::PinholeIntrinsics& k, const std::string& where) {
    if (k.cx >= 0 && k.cx <= k.width && k.cy >= 0 && k.cy <= k.height) return;
    throw InputError(where + ": the principal point (" + formatFigure(k.cx, "%g") + ", " + formatFigure(k.cy, "%g") +
                     ") lies outside the " + std::to_string(k.width) + "x" + std::to_string(k.height) +
                     " images: give the camera's --intrinsics fx,fy,cx,cy");
}

namespace {

// "COLOR,DEPTH,INFO" (or with a fourth, JOINTS, where `joints` allows it): each may be empty.
std::vector<std::string> topicNames(const std::string& text, const std::string& what, bool joints = false) {
    std::vector<std::string> names;
    std::stringstream in(text + ",");  // so that a trailing empty name counts
    for (std::string part; std::getline(in, part, ',');) names.push_back(part);
    if (names.size() != 3 && !(joints && names.size() == 4))
        throw InputError(what + " '" + text + "' must be three topic names COLOR,DEPTH,INFO" +
                         (joints ? " (and JOINTS, HIRO's /joint_states)" : ""));
    for (const std::string& name : names)
        if (name.find_first_of(" \t") != std::string::npos)
            throw InputError(what + " '" + name + "' is not a topic name");
    return names;
}

}  // namespace

RosTopics parseRosTopics(const std::string& text, const std::string& what) {
    const std::vector<std::string> names = topicNames(text, what, true);
    RosTopics topics;
    if (!names[0].empty()) topics.color = names[0];
    if (!names[1].empty()) topics.depth = names[1];
    if (!names[2].empty()) topics.info = names[2];
    if (names.size() == 4 && !names[3].empty()) topics.joint_states = names[3];
    return topics;
}

BagTopics parseBagTopics(const std::string& text, const std::string& what) {
    const std::vector<std::string> names = topicNames(text, what);
    return {names[0], names[1], names[2]};
}

Eigen::Isometry3d parseCameraPose(const std::string& text, const std::string& what) {
    const std::vector<double> v = commaNumbers(text);
    const bool finite = std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
    if (v.size() != 7 || !finite) throw InputError(what + " '" + text + "' must be seven numbers x,y,z,qw,qx,qy,qz");
    const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 0.01)
        throw InputError(what + " '" + text + "': the quaternion's norm is " + std::to_string(q.norm()) + ", not 1");
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = q.normalized().toRotationMatrix();
    X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    return X;
}

std::unique_ptr<FrameSource> openFrameSource(const std::string& spec, const GivenIntrinsics& intrinsics, bool paced) {
    const auto colon = spec.find(':');
    const std::string kind = colon == std::string::npos ? "" : spec.substr(0, colon);
    if (spec == "ros") return openRosSource({});
    if (spec == "freenect") return openFreenect(0);
    if (kind == "freenect") {
        try {
            return openFreenect(std::stoi(spec.substr(colon + 1)));
        } catch (const std::logic_error&) {
            throw InputError("'" + spec + "': freenect:N takes a device number");
        }
    }
    if (spec == "openni2") return openOpenNi2("", paced);
    if (kind == "openni2") return openOpenNi2(spec.substr(colon + 1), paced);
    if (kind == "replay") return openReplay(spec.substr(colon + 1), paced);
    if (kind == "tum") return openTumFolder(spec.substr(colon + 1), intrinsics);
    if (kind == "pcd") return openPcdSequence(spec.substr(colon + 1), intrinsics);
    const fs::path path = spec;
    if (!fs::exists(path)) throw InputError(spec + ": no such file or folder");
    if (fs::is_regular_file(path) && path.extension() == ".bag") return openBag(path, {}, intrinsics);
    if (fs::is_regular_file(path) && path.extension() == ".oni") return openOpenNi2(path.string(), paced);
    if (fs::is_directory(path)) {
        if (fs::exists(path / "recording.json")) return openReplay(path, paced);
        if (fs::exists(path / "rgb.txt") && fs::exists(path / "depth.txt")) return openTumFolder(path, intrinsics);
        for (const auto& e : fs::directory_iterator(path))
            if (e.path().extension() == ".pcd") return openPcdSequence(path, intrinsics);
    }
    throw InputError(
        spec +
        ": not a source this build reads; known: a recording folder (recording.json), a TUM RGB-D "
        "folder (rgb.txt and depth.txt), a folder of PCD clouds, a ROS bag (.bag), an OpenNI2 recording (.oni), or ros, "
        "freenect[:N], openni2[:URI], replay:REC, tum:DIR, pcd:DIR");
}

}  // namespace grasp::capture
