#include "synth/objects.h"

#include <cmath>

#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include "core/errors.h"

namespace grasp::synth {

using geometry::BoxSolid;
using geometry::CapsuleSolid;
using geometry::LatheSolid;
using geometry::TorusArcSolid;
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

// Object colours are kept away from skin tones so that a skin rule has a fair task.
const Eigen::Vector3f kTrayWhite(0.90f, 0.90f, 0.88f);

Eigen::Isometry3d markerOnTop(double x, double y, double z) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    // Printed face up (z_M = z_O) and the marker's "up" (y_M) along +x_O, away from the robot, so
    // the head camera sees it upright: x_M = -y_O, y_M = x_O.
    X.linear() << 0, 1, 0, -1, 0, 0, 0, 0, 1;
    X.translation() = Vector3d(x, y, z + 0.0005);  // a hair above the surface: no z-fighting
    return X;
}

ObjectModel makeBox() {
    ObjectModel m;
    m.name = "box";
    const Vector3d size(0.105, 0.075, 0.100);
    m.parts.push_back({std::make_shared<BoxSolid>(Vector3d(0, 0, size.z() / 2), size), {0.20f, 0.38f, 0.72f}});
    m.marker = {1, 0.055, markerOnTop(0.0, 0.0, size.z())};
    for (int t : {7, 8, 9}) m.regions.push_back({t, Vector3d(0, 0, size.z())});
    return m;
}

ObjectModel makeDish() {
    ObjectModel m;
    m.name = "dish";
    // Profile (r, z), counter-clockwise: foot ring, flat inner bottom, flared wall, rounded rim.
    const std::vector<Vector2d> profile = {{0.0, 0.0},     {0.065, 0.0},   {0.070, 0.004}, {0.110, 0.021},
                                           {0.111, 0.025}, {0.106, 0.025}, {0.066, 0.009}, {0.0, 0.009}};
    m.parts.push_back({std::make_shared<LatheSolid>(profile), {0.93f, 0.93f, 0.95f}});
    m.marker = {2, 0.06, markerOnTop(0.0, 0.0, 0.009)};
    for (int t : {2, 3}) m.regions.push_back({t, Vector3d(-0.104, 0, 0.022)});
    for (int t : {5, 6}) m.regions.push_back({t, Vector3d(0, -0.104, 0.022)});
    return m;
}

ObjectModel makeBottle() {
    ObjectModel m;
    m.name = "bottle";
    const double tray = 0.004;
    m.parts.push_back(
        {std::make_shared<BoxSolid>(Vector3d(-0.040, 0, tray / 2), Vector3d(0.18, 0.10, tray)), kTrayWhite, true});
    const std::vector<Vector2d> profile = {{0.0, 0.0},     {0.033, 0.0},   {0.035, 0.003}, {0.035, 0.150},
                                           {0.030, 0.170}, {0.016, 0.190}, {0.014, 0.200}, {0.016, 0.201},
                                           {0.016, 0.220}, {0.0, 0.220}};
    m.parts.push_back({std::make_shared<LatheSolid>(profile, Vector3d(0, 0, tray)), {0.45f, 0.75f, 0.62f}});
    m.marker = {3, 0.06, markerOnTop(-0.085, 0.0, tray)};
    m.regions.push_back({1, Vector3d(-0.035, 0, 0.10)});
    m.regions.push_back({4, Vector3d(0, -0.035, 0.10)});
    return m;
}

ObjectModel makeMug() {
    ObjectModel m;
    m.name = "mug";
    const double tray = 0.004;
    m.parts.push_back(
        {std::make_shared<BoxSolid>(Vector3d(-0.05, 0, tray / 2), Vector3d(0.20, 0.20, tray)), kTrayWhite, true});
    const Eigen::Vector3f green(0.10f, 0.45f, 0.30f);
    const std::vector<Vector2d> profile = {{0.0, 0.0},     {0.038, 0.0},   {0.040, 0.003}, {0.040, 0.095},
                                           {0.036, 0.095}, {0.036, 0.008}, {0.0, 0.008}};
    m.parts.push_back({std::make_shared<LatheSolid>(profile, Vector3d(0, 0, tray)), green});
    // The handle on the -y side, its ring in the y-z plane.
    Eigen::Isometry3d X_OH = Eigen::Isometry3d::Identity();
    X_OH.linear() << 0, 0, 1, -1, 0, 0, 0, 1, 0;  // handle frame: x = -y_O, y = z_O, z = x_O
    X_OH.translation() = Vector3d(0, -0.040, tray + 0.050);
    m.parts.push_back({std::make_shared<TorusArcSolid>(X_OH, 0.028, 0.0065, -1.35, 1.35), green});
    m.marker = {4, 0.06, markerOnTop(-0.100, 0.0, tray)};
    m.regions.push_back({4, Vector3d(0, -0.068, tray + 0.050)});
    return m;
}

ObjectModel makeKettle() {
    ObjectModel m;
    m.name = "kettle";
    const double tray = 0.004;
    m.parts.push_back(
        {std::make_shared<BoxSolid>(Vector3d(-0.07, 0, tray / 2), Vector3d(0.34, 0.22, tray)), kTrayWhite, true});
    const Eigen::Vector3f steel(0.62f, 0.64f, 0.68f), black(0.08f, 0.08f, 0.09f);
    const std::vector<Vector2d> body = {{0.0, 0.0},     {0.075, 0.0},   {0.085, 0.015}, {0.088, 0.060},
                                        {0.080, 0.110}, {0.060, 0.140}, {0.045, 0.150}, {0.0, 0.150}};
    m.parts.push_back({std::make_shared<LatheSolid>(body, Vector3d(0, 0, tray)), steel});
    const std::vector<Vector2d> knob = {{0.0, 0.0}, {0.012, 0.0}, {0.012, 0.012}, {0.0, 0.016}};
    m.parts.push_back({std::make_shared<LatheSolid>(knob, Vector3d(0, 0, tray + 0.150)), black});
    // The top handle arches over the lid along x.
    Eigen::Isometry3d X_OH = Eigen::Isometry3d::Identity();
    X_OH.linear() << 1, 0, 0, 0, 0, -1, 0, 1, 0;  // ring in the x-z plane
    X_OH.translation() = Vector3d(0, 0, tray + 0.125);
    m.parts.push_back({std::make_shared<TorusArcSolid>(X_OH, 0.075, 0.010, 0.55, M_PI - 0.55), black});
    m.parts.push_back({std::make_shared<CapsuleSolid>(Vector3d(0.070, 0, tray + 0.045),
                                                      Vector3d(0.145, 0, tray + 0.115), 0.018, 0.008),
                       steel});
    m.marker = {5, 0.06, markerOnTop(-0.16, 0.0, tray)};
    m.regions.push_back({7, Vector3d(0, 0, tray + 0.125 + 0.075)});
    return m;
}

}  // namespace

double ObjectModel::signedDistance(const Eigen::Vector3d& p_O, bool with_support) const {
    double d = 1e18;
    for (const auto& part : parts)
        if (with_support || !part.support) d = std::min(d, part.solid->signedDistance(p_O));
    return d;
}

geometry::TriangleMesh ObjectModel::mesh(double detail, bool with_support) const {
    geometry::TriangleMesh out;
    for (const auto& part : parts) {
        if (part.support && !with_support) continue;
        geometry::TriangleMesh m = part.solid->mesh(detail);
        m.colors.assign(m.vertices.size(), part.color);
        out.append(m);
    }
    return out;
}

const GraspRegion* ObjectModel::region(int human_type) const {
    for (const auto& r : regions)
        if (r.human_type == human_type) return &r;
    return nullptr;
}

const std::vector<std::string>& objectNames() {
    static const std::vector<std::string> names = {"box", "dish", "bottle", "mug", "kettle"};
    return names;
}

ObjectModel makeObject(const std::string& name) {
    if (name == "box") return makeBox();
    if (name == "dish") return makeDish();
    if (name == "bottle") return makeBottle();
    if (name == "mug") return makeMug();
    if (name == "kettle") return makeKettle();
    throw InputError("unknown object '" + name + "' (known: box, dish, bottle, mug, kettle)");
}

geometry::TriangleMesh markerQuad(const MarkerSpec& marker) {
    // 4x4 bits + 1-bit black border = 6 cells; the quiet zone adds one white cell each side.
    const double half = 0.5 * marker.size_m * 8.0 / 6.0;
    geometry::TriangleMesh m;
    const Eigen::Vector2f uv[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};  // top-left first, image rows down
    const Eigen::Vector3d corners[4] = {{-half, half, 0}, {half, half, 0}, {half, -half, 0}, {-half, -half, 0}};
    for (int i = 0; i < 4; ++i) {
        m.vertices.push_back((marker.X_OM * corners[i]).cast<float>());
        m.normals.push_back((marker.X_OM.linear() * Eigen::Vector3d::UnitZ()).cast<float>());
        m.colors.emplace_back(1.f, 1.f, 1.f);
        m.uvs.push_back(uv[i]);
    }
    m.triangles = {{0, 3, 2}, {0, 2, 1}};
    return m;
}

cv::Mat markerTexture(const MarkerSpec& marker, int pixels_per_cell) {
    const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_4X4_50);
    cv::Mat bits;
    cv::aruco::drawMarker(dictionary, marker.id, 6 * pixels_per_cell, bits, 1);
    cv::Mat framed(8 * pixels_per_cell, 8 * pixels_per_cell, CV_8UC1, cv::Scalar(255));
    bits.copyTo(framed(cv::Rect(pixels_per_cell, pixels_per_cell, bits.cols, bits.rows)));
    cv::Mat bgr;
    cv::cvtColor(framed, bgr, cv::COLOR_GRAY2BGR);
    return bgr;
}

std::vector<std::pair<std::string, int>> paperCases() {
    return {{"box", 7},  {"box", 8},    {"box", 9},    {"dish", 2},   {"dish", 3}, {"dish", 5},
            {"dish", 6}, {"bottle", 1}, {"bottle", 4}, {"kettle", 7}, {"mug", 4}};
}

}  // namespace grasp::synth
