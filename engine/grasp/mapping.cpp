#include "grasp/mapping.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Eigenvalues>

#include "core/errors.h"
#include "core/json_fields.h"
#include "grasp/grasp_types.h"

namespace grasp::grasping {
namespace {

using Eigen::Vector3d;

nlohmann::json vec(const Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

Eigen::Vector4d tablePlane(const Vector3d& normal, double offset, const JsonReader& r, const std::string& field) {
    if (!(normal.norm() > 0.5)) r.fail(field, "is not a unit normal");
    const double n = normal.norm();
    return Eigen::Vector4d(normal.x() / n, normal.y() / n, normal.z() / n, offset / n);
}

double distanceToLine(const Vector3d& p, const Vector3d& a, const Vector3d& u) {
    const Vector3d d = p - a;
    return (d - d.dot(u) * u).norm();
}

// Least-squares line through the flagged points: centroid and principal axis.
void pcaLine(const std::vector<Vector3d>& pts, const std::vector<bool>& use, Vector3d& centre, Vector3d& axis) {
    centre.setZero();
    int n = 0;
    for (size_t i = 0; i < pts.size(); ++i)
        if (use[i]) centre += pts[i], ++n;
    centre /= n;
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (size_t i = 0; i < pts.size(); ++i)
        if (use[i]) C += (pts[i] - centre) * (pts[i] - centre).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    axis = es.eigenvectors().col(2).normalized();  // eigenvalues ascend
}

std::vector<Vector3d> boxCorners(const Extremes& e) {
    std::vector<Vector3d> c;
    for (int i = 0; i < 8; ++i)
        c.emplace_back(i & 1 ? e.max.x() : e.min.x(), i & 2 ? e.max.y() : e.min.y(), i & 4 ? e.max.z() : e.min.z());
    return c;
}

Extremes extremesOf(const std::vector<Vector3d>& pts) {
    Extremes e{Vector3d::Constant(std::numeric_limits<double>::infinity()),
               Vector3d::Constant(-std::numeric_limits<double>::infinity())};
    for (const auto& p : pts) e.min = e.min.cwiseMin(p), e.max = e.max.cwiseMax(p);
    return e;
}

Eigen::Isometry3d frame(const Eigen::Matrix3d& R, const Vector3d& p) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = R;
    X.translation() = p;
    return X;
}

}  // namespace

std::string modeName(MappingMode mode) { return mode == MappingMode::Paper ? "paper" : "oriented"; }

MappingMode parseMode(const std::string& name, const std::string& where) {
    if (name == "paper") return MappingMode::Paper;
    if (name == "oriented") return MappingMode::Oriented;
    throw InputError(where + ": mode '" + name + "' is neither 'paper' nor 'oriented'");
}

std::optional<LineFit> fitLine(const std::vector<Vector3d>& pts, const LineFitOptions& o) {
    const int n = static_cast<int>(pts.size());
    if (n < std::max(2, o.min_points)) return std::nullopt;
    // RANSAC over every pair (a track has tens of points: all pairs is cheap and deterministic).
    int best_count = -1;
    double best_cost = std::numeric_limits<double>::infinity();
    Vector3d best_a = pts[0], best_u = Vector3d::UnitX();
    const double t = o.inlier_distance_m;
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) {
            const Vector3d d = pts[j] - pts[i];
            if (d.norm() < 0.5 * o.min_extent_m) continue;
            const Vector3d u = d.normalized();
            int count = 0;
            double cost = 0.0;  // MSAC: inliers cost their squared distance, outliers t^2
            for (const auto& p : pts) {
                const double r = distanceToLine(p, pts[i], u);
                if (r < t) ++count, cost += r * r;
                else cost += t * t;
            }
            if (count > best_count || (count == best_count && cost < best_cost))
                best_count = count, best_cost = cost, best_a = pts[i], best_u = u;
        }
    if (best_count < o.min_points) return std::nullopt;

    LineFit fit;
    fit.inlier.assign(n, false);
    for (int i = 0; i < n; ++i) fit.inlier[i] = distanceToLine(pts[i], best_a, best_u) < t;
    // Least squares on the inliers, then once more with the inliers of that line.
    for (int pass = 0; pass < 2; ++pass) {
        pcaLine(pts, fit.inlier, fit.point_W, fit.direction_W);
        std::vector<bool> next(n);
        int count = 0;
        for (int i = 0; i < n; ++i) count += (next[i] = distanceToLine(pts[i], fit.point_W, fit.direction_W) < t);
        if (count < o.min_points) break;
        fit.inlier = next;
    }
    pcaLine(pts, fit.inlier, fit.point_W, fit.direction_W);

    // Orientation from the track's order: the slope of the position along the line over the index.
    double slope = 0.0, mean_i = 0.0, smin = 1e9, smax = -1e9, ss = 0.0;
    int m = 0;
    for (int i = 0; i < n; ++i)
        if (fit.inlier[i]) mean_i += i, ++m;
    mean_i /= m;
    for (int i = 0; i < n; ++i) {
        if (!fit.inlier[i]) continue;
        const double s = (pts[i] - fit.point_W).dot(fit.direction_W);
        slope += (i - mean_i) * s;
        smin = std::min(smin, s), smax = std::max(smax, s);
        const double r = distanceToLine(pts[i], fit.point_W, fit.direction_W);
        ss += r * r;
    }
    if (slope < 0) fit.direction_W = -fit.direction_W;
    fit.inliers = m;
    fit.rms_m = std::sqrt(ss / m);
    fit.extent_m = smax - smin;
    if (fit.extent_m < o.min_extent_m) return std::nullopt;
    return fit;
}

Eigen::Matrix3d gripperRotation(const Vector3d& approach_W, int robot_type) {
    const Vector3d x = approach_W.normalized();
    const Vector3d c = closingAxisW(robot_type);
    Vector3d y = c - c.dot(x) * x;
    assert(y.norm() > 1e-6 && "approach along the closing axis");
    y.normalize();
    Eigen::Matrix3d R;
    R.col(0) = x;
    R.col(1) = y;
    R.col(2) = x.cross(y);
    return R;
}

MappingResult mapGrasp(const MappingInput& in, const MappingOptions& options) {
    const int robot_type = robotType(in.human_type);  // throws for a type outside 1..9
    std::vector<Vector3d> pts;
    std::optional<Vector3d> last_approach;  // the approach frame's origin: the stage's last point
    for (const auto& tp : in.track_W) {
        const bool in_stage = in.approach_end_frame < 0 || tp.frame <= in.approach_end_frame;
        if (in_stage) last_approach = tp.p_W;
        const bool on_line = in.line_frames.empty()
                                 ? in_stage
                                 : std::binary_search(in.line_frames.begin(), in.line_frames.end(), tp.frame);
        if (on_line) pts.push_back(tp.p_W);
    }
    const std::string who = in.source.empty() ? "" : in.source + ": ";
    if (!(in.candidates_W.min.array() <= in.candidates_W.max.array()).all()) {
        return MappingResult::none(who + "no contact candidates (their box is empty)");
    }
    const Vector3d axis = approachDirectionW(approachGroup(in.human_type));
    std::optional<LineFit> line = fitLine(pts, options.line);
    bool line_from_type = false;
    if (!line && in.track_unreliable && options.mode == MappingMode::Paper && pts.size() >= 2) {
        // The observation had too few reliable frames for a line (a hand that stayed nearer than
        // the sensor's minimum range until just above the object): paper mode takes the type's
        // axis, which it uses for the frames anyway, unless what motion there is goes elsewhere.
        const Vector3d moved = pts.back() - pts.front();
        const double off_axis_deg = std::acos(std::clamp(moved.normalized().dot(axis), -1.0, 1.0)) * 180.0 / M_PI;
        if (moved.norm() < 0.01 || off_axis_deg <= options.paper_max_axis_deviation_deg) {
            LineFit f;
            f.point_W = pts.back();
            f.direction_W = axis;
            f.inlier.assign(pts.size(), true);
            f.inliers = static_cast<int>(pts.size());
            f.extent_m = std::abs(moved.dot(axis));
            line = f;
            line_from_type = true;
        }
    }
    if (!line) {
        return MappingResult::none(who + "the approach-stage track (" + std::to_string(pts.size()) +
                                   " points) gives no line: too few points or too little motion");
    }
    // A direction along the closing axis has no gripper frame for this type.
    if (std::abs(line->direction_W.dot(closingAxisW(robot_type))) > 0.98) {
        return MappingResult::none(who + "the hand approached along the closing axis of robot type " +
                                   std::to_string(robot_type) + ": no gripper frame");
    }

    GraspMapping g;
    g.human_type = in.human_type;
    g.robot_type = robot_type;
    g.mode = options.mode;
    g.line = *line;
    g.track_points = static_cast<int>(pts.size());
    g.X_WO = in.X_WO;
    g.object = in.object;
    g.table_plane_W = in.table_plane_W;
    g.line_from_type = line_from_type;
    g.line_axis_deviation_deg = std::acos(std::min(1.0, line->direction_W.dot(axis))) * 180.0 / M_PI;
    if (options.mode == MappingMode::Paper && g.line_axis_deviation_deg > options.paper_max_axis_deviation_deg) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "the approach line is %.0f deg from the %s axis human type %d approaches along",
                      g.line_axis_deviation_deg,
                      axis.z() < 0   ? "-z"
                      : axis.x() > 0 ? "+x"
                                     : "+y",
                      in.human_type);
        return MappingResult::none(who + buf + " (paper mode allows " +
                                   std::to_string(int(options.paper_max_axis_deviation_deg)) +
                                   " deg): the track and the type disagree");
    }
    const Eigen::Matrix3d R_WA = gripperRotation(options.mode == MappingMode::Paper ? axis : line->direction_W,
                                                 robot_type);
    g.X_WA = frame(R_WA, last_approach ? *last_approach : pts.back());  // at the last approach-stage point

    TableOneResult t;
    if (options.mode == MappingMode::Paper) {
        t = tableOne(robot_type, in.candidates_W);
    } else {
        // In A the approach is +x and the closing axis y: that is row 1 of Table I for every type
        // (row 5, say, approaches along -z_W and closes along y_W: -z_W is x_A, y_W is y_A).
        const std::vector<Vector3d>& src = in.candidate_points_W.empty() ? boxCorners(in.candidates_W)
                                                                         : in.candidate_points_W;
        std::vector<Vector3d> in_A;
        for (const auto& p : src) in_A.push_back(R_WA.transpose() * p);
        const TableOneResult a = tableOne(1, extremesOf(in_A));
        t = {R_WA * a.c1, R_WA * a.c2, R_WA * a.target, a.width_m};
    }
    g.c1_W = t.c1;
    g.c2_W = t.c2;
    g.width_m = t.width_m;
    g.X_WT = frame(R_WA, t.target);
    return g;
}

MappingInput mappingInputFromObservation(const nlohmann::json& doc, const std::string& file, int override_type) {
    const JsonReader r(doc, file);
    r.expectFormat("grasp-studio-observation", 1);
    MappingInput in;
    in.source = file;
    const auto& track = r.field("hand_track_W");
    if (!track.is_array()) r.fail("hand_track_W", "must be an array of [frame, x, y, z]");
    for (size_t i = 0; i < track.size(); ++i) {
        const auto& e = track[i];
        if (!e.is_array() || e.size() != 4 || !e[0].is_number_integer() || !e[1].is_number() || !e[2].is_number() ||
            !e[3].is_number())
            r.fail("hand_track_W[" + std::to_string(i) + "]", "must be [frame, x, y, z]");
        in.track_W.push_back({e[0].get<int>(), {e[1].get<double>(), e[2].get<double>(), e[3].get<double>()}});
    }
    if (r.field("approach_end_frame").is_null()) r.fail("approach_end_frame", "is null: the approach never ended");
    in.approach_end_frame = r.integer("approach_end_frame");
    if (r.has("approach_line_frames")) {
        const auto& frames = r.field("approach_line_frames");
        if (!frames.is_array()) r.fail("approach_line_frames", "must be an array of frame numbers");
        for (const auto& f : frames) {
            if (!f.is_number_integer()) r.fail("approach_line_frames", "must hold frame numbers only");
            in.line_frames.push_back(f.get<int>());
        }
        std::sort(in.line_frames.begin(), in.line_frames.end());
    }
    if (r.has("approach_track_reliable")) in.track_unreliable = !r.field("approach_track_reliable").get<bool>();
    if (override_type > 0) {
        checkHumanType(override_type);
        in.human_type = override_type;
    } else {
        if (!r.has("recognition") || r.field("recognition").is_null())
            r.fail("recognition", "is null: no pre-grasp type was recognised (give one with --type)");
        const JsonReader rec = r.child("recognition");
        in.human_type = rec.integer("human_type");
        if (in.human_type < 1 || in.human_type > 9) rec.fail("human_type", "must be within 1..9");
    }
    const JsonReader cc = r.child("contact_candidates");
    if (cc.integer("count") <= 0 || cc.field("min_W").is_null())
        cc.fail("count", "is 0: the hand covered no part of the object");
    in.candidates_W = {cc.vector3("min_W"), cc.vector3("max_W")};
    if (!(in.candidates_W.min.array() <= in.candidates_W.max.array()).all()) cc.fail("min_W", "must not exceed max_W");
    if (r.has("X_WO") && !r.field("X_WO").is_null()) in.X_WO = r.pose("X_WO");
    if (r.has("object_pose") && r.field("object_pose").is_object() && r.field("object_pose").contains("object"))
        in.object = r.child("object_pose").string("object");
    if (r.has("table_plane_W") && !r.field("table_plane_W").is_null()) {
        const JsonReader t = r.child("table_plane_W");
        in.table_plane_W = tablePlane(t.vector3("normal"), t.number("offset"), t, "normal");
    }
    return in;
}

MappingInput mappingInputFromTruth(const nlohmann::json& doc, const std::string& file) {
    const JsonReader r(doc, file);
    r.expectFormat("grasp-studio-truth", 1);
    MappingInput in;
    in.source = file;
    in.human_type = r.integer("human_type");
    if (in.human_type < 1 || in.human_type > 9) r.fail("human_type", "must be within 1..9");
    in.approach_end_frame = r.integer("approach_end_frame");
    const auto& track = r.field("hand_centroids_W");
    if (!track.is_array()) r.fail("hand_centroids_W", "must be an array of [frame, x, y, z]");
    for (size_t i = 0; i < track.size(); ++i) {
        const auto& e = track[i];
        if (!e.is_array() || e.size() != 4 || !e[0].is_number_integer())
            r.fail("hand_centroids_W[" + std::to_string(i) + "]", "must be [frame, x, y, z]");
        if (e[0].get<int>() > in.approach_end_frame) continue;
        in.track_W.push_back({e[0].get<int>(), {e[1].get<double>(), e[2].get<double>(), e[3].get<double>()}});
    }
    const JsonReader ex = r.child("occluded_extremes_W");
    in.candidates_W = {ex.vector3("min"), ex.vector3("max")};
    in.X_WO = r.pose("X_WO");
    in.object = r.string("object");
    // O's origin lies on the table top and its z is up (objects.h).
    in.table_plane_W = Eigen::Vector4d(0.0, 0.0, 1.0, -in.X_WO->translation().z());
    return in;
}

nlohmann::json graspToJson(const GraspMapping& g) {
    nlohmann::json j = {
        {"format", "grasp-studio-grasp"},
        {"version", 1},
        {"human_type", g.human_type},
        {"robot_type", g.robot_type},
        {"mode", modeName(g.mode)},
        {"approach_frame_W", poseToJson(g.X_WA)},
        {"target_frame_W", poseToJson(g.X_WT)},
        {"contact_points_W", {vec(g.c1_W), vec(g.c2_W)}},
        {"width_m", g.width_m},
        {"approach_line_W",
         {{"point", vec(g.line.point_W)},
          {"direction", vec(g.line.direction_W)},
          {"inliers", g.line.inliers},
          {"track_points", g.track_points},
          {"rms_m", g.line.rms_m},
          {"extent_m", g.line.extent_m},
          {"axis_deviation_deg", g.line_axis_deviation_deg},
          {"from_type", g.line_from_type}}},
        {"frames", "gripper frame: x approach (towards the object), y closing (C1 -> C2), z = x cross y"},
    };
    if (!g.object.empty()) j["object"] = g.object;
    if (g.table_plane_W)
        j["table_plane_W"] = {{"normal", vec(g.table_plane_W->head<3>())}, {"offset", g.table_plane_W->w()}};
    if (g.X_WO) {
        const Eigen::Isometry3d X_OW = g.X_WO->inverse();
        j["X_WO"] = poseToJson(*g.X_WO);
        j["approach_frame_O"] = poseToJson(X_OW * g.X_WA);
        j["target_frame_O"] = poseToJson(X_OW * g.X_WT);
        j["contact_points_O"] = {vec(X_OW * g.c1_W), vec(X_OW * g.c2_W)};
    }
    return j;
}

GraspMapping graspFromJson(const nlohmann::json& doc, const std::string& file) {
    const JsonReader r(doc, file);
    r.expectFormat("grasp-studio-grasp", 1);
    GraspMapping g;
    g.human_type = r.integer("human_type");
    checkHumanType(g.human_type);
    g.robot_type = r.integer("robot_type");
    if (g.robot_type < 1 || g.robot_type > 6) r.fail("robot_type", "must be within 1..6");
    g.mode = parseMode(r.string("mode"), file + ": field 'mode'");
    g.X_WA = r.pose("approach_frame_W");
    g.X_WT = r.pose("target_frame_W");
    const auto& c = r.field("contact_points_W");
    if (!c.is_array() || c.size() != 2) r.fail("contact_points_W", "must be [C1, C2]");
    const nlohmann::json cc = {{"c1", c[0]}, {"c2", c[1]}};
    const JsonReader rc(cc, file, "contact_points_W");
    g.c1_W = rc.vector3("c1");
    g.c2_W = rc.vector3("c2");
    g.width_m = r.number("width_m");
    if (g.width_m < 0) r.fail("width_m", "must not be negative");
    if (r.has("X_WO") && !r.field("X_WO").is_null()) g.X_WO = r.pose("X_WO");
    if (r.has("object")) g.object = r.string("object");
    if (r.has("table_plane_W")) {
        const JsonReader t = r.child("table_plane_W");
        g.table_plane_W = tablePlane(t.vector3("normal"), t.number("offset"), t, "normal");
    }
    return g;
}

GraspMapping carryGrasp(const GraspMapping& g, const Eigen::Isometry3d& X_WO_new) {
    assert(g.X_WO);
    const Eigen::Isometry3d X = X_WO_new * g.X_WO->inverse();  // W -> W: old object pose to new
    GraspMapping out = g;
    out.X_WA = X * g.X_WA;
    out.X_WT = X * g.X_WT;
    out.c1_W = X * g.c1_W;
    out.c2_W = X * g.c2_W;
    out.line.point_W = X * g.line.point_W;
    out.line.direction_W = X.linear() * g.line.direction_W;
    out.X_WO = X_WO_new;
    return out;
}

}  // namespace grasp::grasping
