#include "robot/plan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include "core/errors.h"
#include "core/format.h"
#include "geometry/segment.h"
#include "core/json_fields.h"
#include "robot/gripper.h"

namespace grasp::robot {
namespace {

/// A key pose of the reach: the gripper frame in W, and the hand's width there.
struct KeyPose {
    std::string name;
    Eigen::Isometry3d X_WG;
    double width_m;
    bool straight_from_previous;  ///< the gripper moves along a straight line into this pose
};

Eigen::Isometry3d translated(const Eigen::Isometry3d& X, const Eigen::Vector3d& d_W) {
    Eigen::Isometry3d out = X;
    out.translation() += d_W;
    return out;
}

/// The wrist pose that puts the closed pads' centre at X_WG's origin.
Eigen::Isometry3d wristFor(const Eigen::Isometry3d& X_WG, double closed_width_m) {
    return X_WG * X_LGForWidth(closed_width_m).inverse();
}


struct ArmPlan {
    std::vector<Waypoint> waypoints;  // times not yet set
    std::vector<bool> straight;       // per waypoint: reached along a straight line from the previous one
    double margin_rad = std::numeric_limits<double>::infinity();
    double max_position_error_m = 0.0, max_orientation_error_rad = 0.0;
    std::string reason;
};

// Inverse kinematics for the key poses, subdividing a straight segment until the joint-space
// interpolation of each piece stays within `max_line_deviation_m` of the line.
ArmPlan solveArm(const HiroModel& model, Arm arm, const std::vector<KeyPose>& keys, double close_width,
                 const PlanOptions& o) {
    ArmPlan out;
    const auto& joints = model.armJoints(arm);
    auto add = [&](const std::string& name, const IkResult& r, double width, bool straight) {
        out.waypoints.push_back({name, 0.0, r.q, width});
        out.straight.push_back(straight);
        out.margin_rad = std::min(out.margin_rad, r.margin_rad);
        out.max_position_error_m = std::max(out.max_position_error_m, r.position_error_m);
        out.max_orientation_error_rad = std::max(out.max_orientation_error_rad, r.orientation_error_rad);
    };
    const ArmJoints start = initPose(arm);
    IkResult start_result;
    start_result.ok = true;
    start_result.q = start;
    start_result.margin_rad = limitMargin(start, joints).first;
    add("start", start_result, keys.front().width_m, false);

    for (const KeyPose& key : keys) {
        const ArmJoints previous = out.waypoints.back().q;
        const IkResult r = solveIk(model, arm, wristFor(key.X_WG, close_width), o.ik, previous);
        if (!r.ok) {
            out.reason = key.name + " pose: " + r.reason;
            return out;
        }
        if (!key.straight_from_previous) {
            add(key.name, r, key.width_m, false);
            continue;
        }
        // Straight segment: split in halves (in Cartesian space, each half solved by IK seeded from
        // its neighbour) while the interpolated joints' gripper strays from the line.
        const Eigen::Isometry3d X0 = model.forward(arm, previous) * X_LGForWidth(close_width);
        const Eigen::Vector3d a = X0.translation(), b = key.X_WG.translation();
        std::function<bool(const ArmJoints&, const ArmJoints&, double, double, int, const std::string&)> refine =
            [&](const ArmJoints& q0, const ArmJoints& q1, double s0, double s1, int depth, const std::string& label) {
                double worst = 0.0;
                for (int i = 1; i < 8; ++i) {
                    const double u = i / 8.0;
                    const Eigen::Vector3d p =
                        (model.forward(arm, q0 + u * (q1 - q0)) * X_LGForWidth(close_width)).translation();
                    worst = std::max(worst, geometry::distanceToSegment(p, a, b));
                }
                if (worst <= o.max_line_deviation_m || depth >= 5) return true;
                const double sm = 0.5 * (s0 + s1);
                Eigen::Isometry3d Xm = key.X_WG;
                Xm.translation() = a + sm * (b - a);
                const IkResult mid = solveIk(model, arm, wristFor(Xm, close_width), o.ik, q0);
                if (!mid.ok) {
                    out.reason = label + " (on the straight line): " + mid.reason;
                    return false;
                }
                if (!refine(q0, mid.q, s0, sm, depth + 1, label)) return false;
                add(label + formatText(" %.0f%%", 100.0 * sm), mid, key.width_m, true);
                return refine(mid.q, q1, sm, s1, depth + 1, label);
            };
        if (!refine(previous, r.q, 0.0, 1.0, 0, key.name)) return out;
        add(key.name, r, key.width_m, true);
    }
    return out;
}

// Segment durations from the speed limits, then the checks.
void timeWaypoints(Plan& plan, const std::array<JointInfo, 6>& joints, const PlanOptions& o) {
    double t = 0.0;
    for (size_t i = 1; i < plan.waypoints.size(); ++i) {
        const Waypoint& a = plan.waypoints[i - 1];
        Waypoint& b = plan.waypoints[i];
        double dt = 0.0;
        for (int k = 0; k < 6; ++k)
            dt = std::max(dt, std::abs(b.q[k] - a.q[k]) / (o.speed_fraction * joints[k].velocity_rad_s));
        const bool hand_moves = std::abs(b.gripper_width_m - a.gripper_width_m) > 1e-6;
        // Pieces of a subdivided straight segment ("target 50%") need no floor of their own.
        const bool piece = a.name.find('%') != std::string::npos || b.name.find('%') != std::string::npos;
        dt = std::max(dt, hand_moves ? o.hand_close_s : (piece ? 0.1 : o.min_segment_s));
        t += dt;
        b.time_from_start_s = t;
    }
}

void addCheck(Plan& plan, std::string name, bool ok, double value, double limit, std::string unit, std::string detail) {
    plan.checks.push_back({std::move(name), ok, value, limit, std::move(unit), std::move(detail)});
}

void runChecks(Plan& plan, const HiroModel& model, const ArmPlan& solved, const PlanOptions& o) {
    const auto& joints = model.armJoints(plan.arm);
    // Joint limits over every waypoint (the interpolation between them stays inside: the limits are a box).
    double margin = std::numeric_limits<double>::infinity();
    std::string where;
    for (const Waypoint& w : plan.waypoints) {
        const auto [m, k] = limitMargin(w.q, joints);
        if (m < margin) margin = m, where = joints[k].name + " at " + w.name;
    }
    addCheck(plan, "joint_limits", margin >= 0.0, margin, 0.0, "rad margin", where);

    double speed = 0.0;
    where.clear();
    for (size_t i = 1; i < plan.waypoints.size(); ++i) {
        const Waypoint &a = plan.waypoints[i - 1], &b = plan.waypoints[i];
        const double dt = b.time_from_start_s - a.time_from_start_s;
        for (int k = 0; k < 6; ++k) {
            const double f = std::abs(b.q[k] - a.q[k]) / dt / joints[k].velocity_rad_s;
            if (f > speed) speed = f, where = joints[k].name + " from " + a.name + " to " + b.name;
        }
    }
    addCheck(plan, "speed_limits", speed <= 1.0, speed, 1.0, "of the joint's speed limit", where);

    addCheck(plan, "ik_accuracy", solved.max_position_error_m <= 10.0 * o.ik.position_tolerance_m,
             solved.max_position_error_m, 10.0 * o.ik.position_tolerance_m, "m",
             formatText("orientation error %.2g rad", solved.max_orientation_error_rad));

    // Clearance above the table, sampled along the whole trajectory as the controller interpolates it.
    double finger_min = std::numeric_limits<double>::infinity(), link_min = finger_min;
    std::string finger_where, link_where;
    const double T = plan.duration_s();
    const int samples = std::max(50, static_cast<int>(T / 0.02));
    for (int s = 0; s <= samples; ++s) {
        const double t = T * s / samples;
        const auto frames = model.linkPoses(plan.arm, jointsAt(plan, t));
        const Eigen::Isometry3d& X_WL = frames[5];
        for (const Eigen::Vector3d& p_L : fingerTipPointsL(gripperWidthAt(plan, t))) {
            const double h = plan.goal.table.heightOf(X_WL * p_L);
            if (h < finger_min) finger_min = h, finger_where = formatText("t = %.2f s", t);
        }
        for (int k = 0; k + 1 < 6; ++k)
            for (int i = 0; i <= 4; ++i) {
                const Eigen::Vector3d p = frames[k].translation() +
                                          (i / 4.0) * (frames[k + 1].translation() - frames[k].translation());
                const double h = plan.goal.table.heightOf(p);
                if (h < link_min)
                    link_min = h,
                    link_where = model.armJoints(plan.arm)[k + 1].name + formatText(" link at t = %.2f s", t);
            }
    }
    addCheck(plan, "finger_table_clearance", finger_min >= o.finger_clearance_m, finger_min, o.finger_clearance_m, "m",
             finger_where);
    addCheck(plan, "link_table_clearance", link_min >= o.link_clearance_m, link_min, o.link_clearance_m, "m",
             link_where);

    // Where the object's surface is known: the open fingers reach the target without passing
    // through it, along the trajectory as the controller interpolates it (the sim's test). The
    // target's retreat avoids this where it can; where it cannot (a grasp low on the sides of a box
    // as long as the hand opens wide: the fingers' sloping proximal links meet its top edge), the
    // plan is refused here rather than sent.
    if (!plan.goal.object_points_W.empty()) {
        double t_target = T;
        for (const Waypoint& w : plan.waypoints)
            if (w.name == "target") t_target = w.time_from_start_s;
        const FingerCollision hit = fingersThroughObject(model, plan, plan.goal.object_points_W, t_target, 0.02,
                                                         o.finger_radius_m);
        addCheck(plan, "fingers_clear_object", hit.points == 0, hit.points, 0.0, "surface samples inside a finger",
                 hit.points ? formatText("t = %.2f s", hit.time_s) : "open fingers, start to target");
        // A plan that knows its pads close on air must not be sent: the sim (and HIRO) would find
        // the hand empty. Refused with the reason, like an unreachable one.
        addCheck(plan, "pads_close_on_object", plan.closes_on_surface, plan.closes_on_surface ? 1.0 : 0.0, 1.0,
                 "(1: object material between the closed pads)",
                 plan.closes_on_surface
                     ? "the pads close on the object"
                     : formatText("the pads would close on air: the target moved back %.1f mm, the hand closing "
                                  "to %.1f mm",
                                  1000.0 * plan.target_raised_m, 1000.0 * plan.close_width_m));
    }

    // The straight segments: how far the gripper strays from its line between waypoints.
    double stray = 0.0;
    where.clear();
    for (size_t i = 1; i < plan.waypoints.size(); ++i) {
        if (!solved.straight[i]) continue;
        const Waypoint &a = plan.waypoints[i - 1], &b = plan.waypoints[i];
        const Eigen::Vector3d pa = (model.forward(plan.arm, a.q) * X_LGForWidth(plan.close_width_m)).translation();
        const Eigen::Vector3d pb = (model.forward(plan.arm, b.q) * X_LGForWidth(plan.close_width_m)).translation();
        for (int j = 1; j < 10; ++j) {
            const Eigen::Vector3d p = (model.forward(plan.arm, a.q + (j / 10.0) * (b.q - a.q)) *
                                       X_LGForWidth(plan.close_width_m))
                                          .translation();
            const double d = geometry::distanceToSegment(p, pa, pb);
            if (d > stray) stray = d, where = a.name + " to " + b.name;
        }
    }
    addCheck(plan, "straight_line_deviation", stray <= 2.0 * o.max_line_deviation_m, stray,
             2.0 * o.max_line_deviation_m, "m", where);
}

}  // namespace

bool Plan::safe() const {
    return std::all_of(checks.begin(), checks.end(), [](const PlanCheck& c) { return c.ok; });
}

std::string Plan::refusal() const {
    for (const PlanCheck& c : checks)
        if (!c.ok)
            return c.name + " failed: " + formatText("%.4g", c.value) + " " + c.unit + " against " +
                   formatText("%.4g", c.limit) + (c.detail.empty() ? "" : " (" + c.detail + ")");
    return "";
}

namespace {
// Where the object's surface is known and the mapped pads would not grip it, they close on what lies
// between them: the target slides along the closing axis to the middle of that material and the
// width becomes its thickness. A real hand closes until it meets the object; the mapped contacts
// come from the hidden candidates' box, which beside a thin tilted wall (a dish's rim pinched at an
// angle) holds more air than dish. No pinch (nullopt): the pads would close on air.
struct Pinch {
    double slide_m = 0.0;  ///< along the target frame's y (the closing axis)
    double width_m = 0.0;  ///< the material's thickness between the pads
};
std::optional<Pinch> pinchOnSurface(const Eigen::Isometry3d& X_WT, double width_m,
                                    const std::vector<Eigen::Vector3d>& points_W, const PlanOptions& o) {
    const double window = 0.5 * width_m + o.pinch_search_m;
    const Eigen::Isometry3d X_TW = X_WT.inverse();
    double y_min = std::numeric_limits<double>::infinity(), y_max = -y_min;
    for (const Eigen::Vector3d& p_W : points_W) {
        const Eigen::Vector3d p = X_TW * p_W;
        if (std::abs(p.x()) > o.pad_half_length_m || std::abs(p.z()) > o.pad_half_width_m || std::abs(p.y()) > window)
            continue;
        y_min = std::min(y_min, p.y()), y_max = std::max(y_max, p.y());
    }
    if (!(y_min <= y_max)) return std::nullopt;  // nothing there: the pads would close on air
    // As mapped where the mapped pads already close on it: material reaches within the grip
    // tolerance of each closed pad's face, or past it (pressed, as the sim has it).
    const double half_closed = 0.5 * std::max(0.0, width_m - o.squeeze_m);
    if (y_min <= -half_closed + o.grip_tolerance_m && y_max >= half_closed - o.grip_tolerance_m)
        return Pinch{0.0, width_m};
    // Material that runs out of the window goes on further than the pads could close around.
    const double edge = window - 0.002;
    if (y_min < -edge || y_max > edge) return std::nullopt;
    return Pinch{0.5 * (y_min + y_max), y_max - y_min};
}

// The lowest of the pads' tips over the table with the gripper frame at X_WG, the hand at `width_m`
// and the wrist placed for `closed_width_m`.
double lowestTipHeight(const GraspGoal& goal, const Eigen::Isometry3d& X_WG, double width_m, double closed_width_m) {
    double lowest = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& p_L : fingerTipPointsL(width_m))
        lowest = std::min(lowest, goal.table.heightOf(wristFor(X_WG, closed_width_m) * p_L));
    return lowest;
}

// The target `back` behind X_WT_mapped along the approach, its pads closed on the object's surface
// there (pinchOnSurface over `points_W`).
struct Fit {
    Eigen::Isometry3d X_WT;
    double width_m, close_m, slide_m;
    bool on_surface;         ///< the pads close on material found between them
    Eigen::Isometry3d X_WA;  ///< where the last straight stretch to the target starts
};
Fit fitOnSurface(const GraspGoal& goal, const Eigen::Isometry3d& X_WT_mapped, double back,
                 const std::vector<Eigen::Vector3d>& points_W, const PlanOptions& o) {
    Fit f{translated(X_WT_mapped, -back * goal.X_WT.linear().col(0)), goal.width_m, 0.0, 0.0, false, goal.X_WA};
    if (const auto pinch = pinchOnSurface(f.X_WT, goal.width_m, points_W, o)) {
        f.X_WT.translation() += pinch->slide_m * goal.X_WT.linear().col(1);
        f.width_m = pinch->width_m, f.slide_m = pinch->slide_m, f.on_surface = true;
    }
    f.close_m = std::clamp(f.width_m - o.squeeze_m, 0.0, kGripperMaxWidthM);
    return f;
}

// Where and how the hand closes for a goal, worked out once before any arm is tried.
struct Reach {
    std::vector<Eigen::Vector3d> near;  ///< the object's surface within reach of the fingers
    Eigen::Isometry3d X_WT_mapped;      ///< the mapped target, moved back where the fingertips meet the table
    Fit fit{};                          ///< where the pads close, and where the last straight stretch starts
    double raised_m = 0.0;              ///< how far the target moved back along the approach
    double open_m = 0.0;                ///< the hand's width while reaching
    double contact_miss_m = 0.0;        ///< how far the closed pads end from the line C1-C2
    std::vector<std::string> notes;     ///< what changed from the mapping, and why
};

// The first step: the pads closed on the surface at the mapped target, the target moved back
// where the closed fingertips would meet the table.
Reach reachClearOfTable(const GraspGoal& goal, const PlanOptions& o) {
    const Eigen::Vector3d n = goal.table.normal_W;
    const Eigen::Vector3d x_G = goal.X_WT.linear().col(0);
    Reach reach;
    for (const auto& p : goal.object_points_W)
        if ((p - goal.X_WT.translation()).norm() < 0.2) reach.near.push_back(p);
    reach.X_WT_mapped = goal.X_WT;
    reach.fit = fitOnSurface(goal, goal.X_WT, 0.0, reach.near, o);

    // The closed fingertips must clear the table; along a downward approach the target can move
    // back (a shallower grasp) instead.
    const double lowest = lowestTipHeight(goal, reach.fit.X_WT, reach.fit.close_m, reach.fit.close_m);
    if (lowest < o.finger_clearance_m && x_G.dot(n) < -0.5) {
        reach.raised_m = (o.finger_clearance_m + 1e-4 - lowest) / -x_G.dot(n);
        reach.X_WT_mapped.translation() -= reach.raised_m * x_G;
        reach.fit = fitOnSurface(goal, reach.X_WT_mapped, 0.0, reach.near, o);
        reach.notes.push_back(formatText(
            "target moved back %.1f mm along the approach so the closed fingertips stay %.0f mm above the table",
            1000.0 * reach.raised_m, 1000.0 * o.finger_clearance_m));
    }
    return reach;
}

// Open wide for the reach, but where the hand closes across the table's normal the lower finger
// must stay above the table: open no wider than the target's height allows.
double openingWidth(const GraspGoal& goal, const Fit& fit, const PlanOptions& o, std::vector<std::string>& notes) {
    const Eigen::Vector3d n = goal.table.normal_W;
    const Eigen::Vector3d y_G = goal.X_WT.linear().col(1);
    double open = std::min(kGripperMaxWidthM, std::max(o.open_width_m, goal.width_m + 0.02));
    const double tilt = std::abs(y_G.dot(n));
    if (tilt > 0.1) {
        const double height = goal.table.heightOf(fit.X_WT.translation());
        const double fits = 2.0 * (height - o.finger_clearance_m - o.finger_half_thickness_m) / tilt;
        if (fits < open) {
            open = std::max(fits, goal.width_m + 2.0 * o.min_open_gap_m);
            notes.push_back(
                formatText("the hand opens only to %.1f mm: it closes across the table %.1f mm below the target",
                           1000.0 * open, 1000.0 * height));
        }
    }
    return std::min(open, kGripperMaxWidthM);
}

// Whether the open fingers, sliding in from f.X_WA to f.X_WT in 5 mm steps, pass through a point
// of `near`.
bool fingersPassThrough(const Fit& f, const std::array<FingerSegments, 2>& fingers,
                        const std::vector<Eigen::Vector3d>& near, const PlanOptions& o) {
    const Eigen::Isometry3d X_GL = X_LGForWidth(f.close_m).inverse();
    const Eigen::Vector3d from = f.X_WA.translation(), to = f.X_WT.translation();
    const int steps = std::max(1, static_cast<int>((to - from).norm() / 0.005));
    // The fingers' box in L: most points lie outside it and need no distance to a segment.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const FingerSegments& finger : fingers)
        for (const Eigen::Vector3d* q : {&finger.pivot, &finger.knuckle, &finger.tip})
            lo = lo.cwiseMin(*q), hi = hi.cwiseMax(*q);
    lo.array() -= o.finger_radius_m, hi.array() += o.finger_radius_m;
    for (int i = 0; i <= steps; ++i) {
        Eigen::Isometry3d X = f.X_WT;
        X.translation() = from + (to - from) * (double(i) / steps);
        const Eigen::Isometry3d X_LW = (X * X_GL).inverse();
        for (const auto& p : near) {
            const Eigen::Vector3d p_L = X_LW * p;
            if ((p_L.array() < lo.array()).any() || (p_L.array() > hi.array()).any()) continue;
            if (insideFingers(fingers, p_L, o.finger_radius_m)) return true;
        }
    }
    return false;
}

// Stop short where the open fingers, sliding in along the approach, would pass through the object.
void retreatFromObject(const GraspGoal& goal, const PlanOptions& o, Reach& reach) {
    const Eigen::Vector3d x_G = goal.X_WT.linear().col(0);
    const auto fingers = fingerSegmentsL(reach.open_m, o.finger_radius_m);
    auto collides = [&](const Fit& f) { return fingersPassThrough(f, fingers, reach.near, o); };
    // The least retreat at which the open fingers slide in freely, the fingertips clear the
    // table and the pads meet material; where the pads meet none at any (the candidates' far
    // extreme lies over a dish's hollow, and the rim is further back than the search), the
    // least free one. No further back than the approach frame: the last stretch still moves
    // towards the object. Where the stretch from the approach frame comes down across the
    // object (it starts off the target's approach line), the fingers may come straight in
    // along the approach axis from as far back instead.
    const double room = std::max(0.0, (reach.X_WT_mapped.translation() - goal.X_WA.translation()).dot(x_G));
    const double run_in = std::max(room, o.min_pre_approach_m);
    std::optional<std::pair<double, Fit>> free, gripping;  // (retreat, fit)
    for (double back = 0.0; back <= std::min(o.max_retreat_m, room) + 1e-9 && !gripping; back += 0.0025) {
        Fit f = fitOnSurface(goal, reach.X_WT_mapped, back, reach.near, o);
        if (collides(f)) {
            f.X_WA = translated(f.X_WT, -run_in * x_G);
            if (collides(f)) continue;
        }
        const bool tips_clear = std::min(lowestTipHeight(goal, f.X_WT, reach.open_m, f.close_m),
                                         lowestTipHeight(goal, f.X_WT, f.close_m, f.close_m)) >= o.finger_clearance_m;
        if (!tips_clear) continue;
        if (!free) free.emplace(back, f);
        if (f.on_surface) gripping.emplace(back, f);
    }
    const auto& chosen = gripping ? gripping : free;
    if (chosen && chosen->first > 0.0) {
        reach.fit = chosen->second;
        reach.raised_m += chosen->first;
        const bool deeper_is_free = gripping && free && free->first < gripping->first;
        reach.notes.push_back(formatText("target moved back %.1f mm along the approach: ", 1000.0 * chosen->first) +
                              (deeper_is_free ? "deeper, the pads would close on air"
                                              : "deeper, a finger would pass through the object"));
    } else if (chosen) {
        reach.fit = chosen->second;
    }
    if (!reach.fit.X_WA.isApprox(goal.X_WA))
        reach.notes.push_back(
            formatText("the fingers come straight in along the approach axis from %.0f mm back: from the approach "
                       "frame they would come down across the object",
                       1000.0 * run_in));
}

// The reach for a goal the gripper can take, the same for either arm: clear of the table, the
// opening, clear of the object, then how far the closed pads end from the contacts.
Reach reachFor(const GraspGoal& goal, const PlanOptions& o) {
    Reach reach = reachClearOfTable(goal, o);
    reach.open_m = openingWidth(goal, reach.fit, o, reach.notes);
    if (!reach.near.empty()) retreatFromObject(goal, o, reach);
    const Fit& fit = reach.fit;
    if (std::abs(fit.slide_m) > 0.0005 || std::abs(fit.width_m - goal.width_m) > 0.0005)
        reach.notes.push_back(
            formatText("the pads close on the object's surface: the target slides %+.1f mm along the closing axis, "
                       "the width is %.1f mm (mapped %.1f mm)",
                       1000.0 * fit.slide_m, 1000.0 * fit.width_m, 1000.0 * goal.width_m));
    const Eigen::Vector3d x_G = goal.X_WT.linear().col(0);
    const Eigen::Isometry3d& X_WT = fit.X_WT;
    const double close = fit.close_m;
    // How far the closed pads end from the line C1-C2 (moved back with the target), as the sim measures.
    const Eigen::Vector3d moved_back = -reach.raised_m * x_G;
    reach.contact_miss_m = padsOffContactLine(X_WT * Eigen::Vector3d(0, -0.5 * close, 0),
                                              X_WT * Eigen::Vector3d(0, 0.5 * close, 0), goal.c1_W + moved_back,
                                              goal.c2_W + moved_back);
    return reach;
}

// The key poses of the reach with the pre-approach `back_m` behind the approach frame.
std::vector<KeyPose> keyPoses(const GraspGoal& goal, const Reach& reach, const PlanOptions& o, double back_m,
                              bool turned) {
    const Eigen::Isometry3d& X_WT = reach.fit.X_WT;
    const Eigen::Isometry3d& X_WA = reach.fit.X_WA;
    const double open = reach.open_m, close = reach.fit.close_m;
    const Eigen::Vector3d up = o.lift_m * goal.table.normal_W;
    // The two fingers are alike, so the gripper turned half a turn about its approach axis makes
    // the same grasp with the pads swapped; that wrist can put the hand where the other cannot.
    const Eigen::Isometry3d half_turn(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
    const Eigen::Vector3d back = -back_m * X_WA.linear().col(0);
    const Eigen::Isometry3d A = turned ? X_WA * half_turn : X_WA, T = turned ? X_WT * half_turn : X_WT;
    return std::vector<KeyPose>{
        {"pre_approach", translated(A, back), open, false},
        {"approach", A, open, true},
        {"target", T, open, true},
        {"close", T, close, false},
        {"lift", translated(T, up), close, true},
    };
}

// One arm's inverse kinematics for the reach, and the pre-approach and wrist it took.
struct ArmReach {
    ArmPlan solved;
    double back_m;  ///< the pre-approach distance used
    bool turned;    ///< the gripper turned half a turn about the approach axis
};

ArmReach solveReach(const HiroModel& model, Arm arm, const GraspGoal& goal, const Reach& reach, const PlanOptions& o) {
    const double close = reach.fit.close_m;
    // Shorter pre-approach distances where the arm cannot reach the full one.
    ArmPlan solved;
    double back = o.pre_approach_m;
    bool turned = false;
    for (;; back = std::max(o.min_pre_approach_m, back - 0.02)) {
        solved = solveArm(model, arm, keyPoses(goal, reach, o, back, false), close, o);
        if (!solved.reason.empty()) {
            ArmPlan other = solveArm(model, arm, keyPoses(goal, reach, o, back, true), close, o);
            turned = other.reason.empty();
            if (turned) solved = std::move(other);
        }
        if (solved.reason.empty() || back <= o.min_pre_approach_m) break;
    }
    return ArmReach{std::move(solved), back, turned};
}

// The plan of an arm that reaches: the reach's figures and notes with the arm's own, timed and checked.
Plan armPlan(const HiroModel& model, const GraspGoal& goal, Arm arm, const Reach& reach, const ArmReach& arm_reach,
             const PlanOptions& o) {
    const double close = reach.fit.close_m, back = arm_reach.back_m;
    const bool turned = arm_reach.turned;
    Plan plan;
    plan.arm = arm;
    plan.goal = goal;
    for (const auto& j : model.armJoints(arm)) plan.joint_names.push_back(j.name);
    plan.waypoints = arm_reach.solved.waypoints;
    plan.close_width_m = close;
    plan.hand_angles_rad = *handAnglesForWidth(close);
    plan.joint5_offset_x_m = model.options().joint5_offset_x_m;
    plan.open_width_m = reach.open_m;
    plan.pre_approach_m = back;
    plan.target_raised_m = reach.raised_m;
    plan.target_slide_m = reach.fit.slide_m;
    plan.closes_on_surface = reach.fit.on_surface;
    plan.contact_miss_m = reach.contact_miss_m;
    plan.gripper_turned = turned;
    plan.notes = reach.notes;
    if (turned)
        plan.notes.push_back(
            "the gripper is turned half a turn about the approach axis (the pads swap C1 and C2): the " + armName(arm) +
            " arm does not reach the grasp as mapped");
    if (back < o.pre_approach_m - 1e-9)
        plan.notes.push_back(
            formatText("pre-approach %.0f mm back instead of %.0f mm: ", 1000.0 * back, 1000.0 * o.pre_approach_m) +
            "the " + armName(arm) + " arm does not reach further back");
    timeWaypoints(plan, model.armJoints(arm), o);
    runChecks(plan, model, arm_reach.solved, o);
    return plan;
}

PlanResult planAsGiven(const HiroModel& model, const GraspGoal& goal, const PlanOptions& o) {
    if (!std::isfinite(goal.width_m)) throw InputError("the grasp width is not a number");
    if (goal.width_m > kGripperMaxWidthM && !goal.object_points_W.empty()) {
        // Table I's box spans what the hand hid, which can be wider than the object itself: where
        // the material between the pads fits the open hand, the pads close on it.
        if (pinchOnSurface(goal.X_WT, kGripperMaxWidthM, goal.object_points_W, o)) {
            GraspGoal fitting = goal;
            fitting.width_m = kGripperMaxWidthM;
            PlanResult r = planAsGiven(model, fitting, o);
            if (r.plan) {
                r.plan->goal = goal;  // the plan keeps the mapping it was given
                r.plan->notes.insert(
                    r.plan->notes.begin(),
                    formatText("the mapped width %.1f mm is more than the gripper opens (%.1f mm); the object "
                               "between the pads fits the open hand, and they close on it",
                               1000.0 * goal.width_m, 1000.0 * kGripperMaxWidthM));
            }
            return r;
        }
    }
    if (goal.width_m < 0.0 || goal.width_m > kGripperMaxWidthM) {
        // A grasp HIRO's hand cannot make: refused like one no arm reaches.
        return {Outcome<Plan>::none(formatText("the grasp is %.1f mm wide: HIRO's gripper opens 0 to %.1f mm",
                                               1000.0 * goal.width_m, 1000.0 * kGripperMaxWidthM)),
                {}};
    }
    const Reach reach = reachFor(goal, o);

    std::vector<Arm> arms;
    if (o.arm != ArmChoice::Right) arms.push_back(Arm::Left);
    if (o.arm != ArmChoice::Left) arms.push_back(Arm::Right);
    std::vector<ArmAttempt> attempts;
    std::optional<Plan> best;
    double best_margin = -std::numeric_limits<double>::infinity();
    for (Arm arm : arms) {
        const ArmReach arm_reach = solveReach(model, arm, goal, reach, o);
        const ArmPlan& solved = arm_reach.solved;
        ArmAttempt attempt{arm, solved.reason.empty(), solved.reason.empty() ? solved.margin_rad : 0.0, solved.reason};
        attempts.push_back(attempt);
        if (!attempt.reached) continue;
        Plan plan = armPlan(model, goal, arm, reach, arm_reach, o);
        // Auto: a safe plan beats an unsafe one; then the larger joint-limit margin.
        const double score = (plan.safe() ? 100.0 : 0.0) + solved.margin_rad;
        if (!best || score > best_margin) best_margin = score, best = std::move(plan);
    }
    if (!best) {
        std::string reasons;
        for (const ArmAttempt& a : attempts) reasons += (reasons.empty() ? "" : "; ") + a.reason;
        return {Outcome<Plan>::none(reasons), attempts};
    }
    best->attempts = attempts;
    return {std::move(*best), attempts};
}

// Where along the approach, from the target back, the pads first find material to close on (the
// tilt's pivot: turned about a target in the air over a dish's hollow, the approach would miss the
// rim it is meant to pinch). The target itself where nothing is found or the surface is unknown.
Eigen::Vector3d surfacePivot(const GraspGoal& goal, const PlanOptions& o) {
    const Eigen::Vector3d x_G = goal.X_WT.linear().col(0);
    const double room = std::max(0.0, (goal.X_WT.translation() - goal.X_WA.translation()).dot(x_G));
    for (double back = 0.0; !goal.object_points_W.empty() && back <= std::min(o.max_retreat_m, room) + 1e-9;
         back += 0.0025) {
        const Fit f = fitOnSurface(goal, goal.X_WT, back, goal.object_points_W, o);
        if (f.on_surface && lowestTipHeight(goal, f.X_WT, f.close_m, f.close_m) >= o.finger_clearance_m)
            return f.X_WT.translation();
    }
    return goal.X_WT.translation();
}

// The goal moved rigidly by R (W to W): its frames and contacts; the object stays where it is.
GraspGoal turnedBy(const GraspGoal& goal, const Eigen::Isometry3d& R) {
    GraspGoal out = goal;
    out.X_WA = R * goal.X_WA;
    out.X_WT = R * goal.X_WT;
    out.c1_W = R * goal.c1_W;
    out.c2_W = R * goal.c2_W;
    return out;
}

// The goal turned by `deg` about the horizontal axis across its approach, through `pivot`.
GraspGoal tilted(const GraspGoal& goal, double deg, const Eigen::Vector3d& pivot) {
    const Eigen::Vector3d x = goal.X_WT.linear().col(0);
    Eigen::Vector3d axis = x.cross(goal.table.normal_W);
    if (axis.norm() < 0.3) axis = goal.X_WT.linear().col(1);  // a vertical approach tilts about the closing axis
    Eigen::Isometry3d R = Eigen::Isometry3d::Identity();
    R.linear() = Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
    R.translation() = pivot - R.linear() * pivot;
    return turnedBy(goal, R);
}

// The goal swung by `deg` about the table's normal through `pivot`: the same contact approached
// from another side, as a person walks round a round dish or bottle to reach it.
GraspGoal swung(const GraspGoal& goal, double deg, const Eigen::Vector3d& pivot) {
    Eigen::Isometry3d R = Eigen::Isometry3d::Identity();
    R.linear() = Eigen::AngleAxisd(deg * M_PI / 180.0, goal.table.normal_W.normalized()).toRotationMatrix();
    R.translation() = pivot - R.linear() * pivot;
    return turnedBy(goal, R);
}
}  // namespace

PlanResult planGrasp(const HiroModel& model, const GraspGoal& goal, const PlanOptions& o) {
    // Good: safe, and where the object's surface is known, closing on it with the pads near C1, C2.
    const bool surface_known = !goal.object_points_W.empty();
    auto good = [&](const Plan& p) {
        return p.safe() && (!surface_known || (p.closes_on_surface && p.contact_miss_m <= o.contact_tolerance_m));
    };
    // Among safe plans that are not good: closing on the surface first, then nearer the contacts.
    auto better = [](const Plan& a, const Plan& b) {
        if (a.closes_on_surface != b.closes_on_surface) return a.closes_on_surface;
        return a.contact_miss_m < b.contact_miss_m;
    };
    PlanResult first = planAsGiven(model, goal, o);
    if ((first.plan && good(*first.plan)) || o.tilt_step_deg <= 0.0) return first;
    std::string as_mapped = "is out of reach (" + first.plan.reason() + ")";
    if (first.plan && !first.plan->safe()) as_mapped = "is unsafe (" + first.plan->refusal() + ")";
    else if (first.plan && !first.plan->closes_on_surface) as_mapped = "closes on air";
    else if (first.plan) as_mapped = formatText("ends %.1f mm from the contacts", 1000.0 * first.plan->contact_miss_m);

    // Tilt the approach: downward (negative about x cross n) first, then upward, growing. The
    // first good plan wins; failing that, the best safe one.
    std::optional<PlanResult> safe;
    if (first.plan && first.plan->safe()) safe = first;
    const Eigen::Vector3d pivot = surfacePivot(goal, o);
    const std::string about = pivot.isApprox(goal.X_WT.translation())
                                  ? std::string(" about the target")
                                  : formatText(" about where the pads meet the object, %.0f mm from the target",
                                               1000.0 * (pivot - goal.X_WT.translation()).norm());
    // Each variant in turn: the first good plan wins; failing all, the best safe one.
    auto attempt = [&](const GraspGoal& variant, double tilt_deg, double swing_deg, const std::string& note) {
        PlanResult r = planAsGiven(model, variant, o);
        if (!r.plan || !r.plan->safe()) return false;
        r.plan->tilt_deg = tilt_deg;
        r.plan->swing_deg = swing_deg;
        r.plan->notes.push_back(note + about + ": as mapped, the grasp " + as_mapped);
        if (good(*r.plan)) {
            safe = std::move(r);
            return true;
        }
        if (!safe || better(*r.plan, *safe->plan)) safe = std::move(r);
        return false;
    };
    // Tilt the approach: downward (negative about x cross n) first, then upward, growing.
    for (double step = o.tilt_step_deg; step <= o.max_tilt_deg + 1e-9; step += o.tilt_step_deg)
        for (double deg : {-step, step})
            if (attempt(tilted(goal, deg, pivot), deg, 0.0,
                        formatText("approach tilted %.0f deg ", std::abs(deg)) + (deg < 0 ? "downward" : "upward")))
                return *safe;
    // Then swing it about the vertical, where it is not vertical itself: the arm that could not
    // reach round the object's far side comes at the same contact from nearer its shoulder.
    const bool horizontal_ish = std::abs(goal.X_WT.linear().col(0).dot(goal.table.normal_W)) < 0.5;
    if (horizontal_ish && o.swing_step_deg > 0.0)
        for (double step = o.swing_step_deg; step <= o.max_swing_deg + 1e-9; step += o.swing_step_deg)
            for (double deg : {-step, step})
                if (attempt(swung(goal, deg, pivot), 0.0, deg,
                            formatText("approach swung %.0f deg ", std::abs(deg)) +
                                (deg < 0 ? "clockwise" : "anticlockwise") + " seen from above"))
                    return *safe;
    return safe ? *safe : first;
}

namespace {
// The segment containing t and the fraction along it.
std::pair<size_t, double> segmentAt(const Plan& plan, double t) {
    const auto& w = plan.waypoints;
    if (w.empty()) return {0, 0.0};
    if (t <= w.front().time_from_start_s) return {0, 0.0};
    for (size_t i = 1; i < w.size(); ++i)
        if (t <= w[i].time_from_start_s) {
            const double dt = w[i].time_from_start_s - w[i - 1].time_from_start_s;
            return {i - 1, dt > 0.0 ? (t - w[i - 1].time_from_start_s) / dt : 1.0};
        }
    return {w.size() - 1, 0.0};
}
}  // namespace

ArmJoints jointsAt(const Plan& plan, double t) {
    if (plan.waypoints.empty()) return ArmJoints::Zero();
    const auto [i, u] = segmentAt(plan, t);
    if (i + 1 >= plan.waypoints.size()) return plan.waypoints.back().q;
    return plan.waypoints[i].q + u * (plan.waypoints[i + 1].q - plan.waypoints[i].q);
}

double gripperWidthAt(const Plan& plan, double t) {
    if (plan.waypoints.empty()) return 0.0;
    const auto [i, u] = segmentAt(plan, t);
    if (i + 1 >= plan.waypoints.size()) return plan.waypoints.back().gripper_width_m;
    const double a = plan.waypoints[i].gripper_width_m, b = plan.waypoints[i + 1].gripper_width_m;
    return a + u * (b - a);
}

FingerCollision fingersThroughObject(const HiroModel& model, const Plan& plan,
                                     const std::vector<Eigen::Vector3d>& points_W, double t_end_s, double step_s,
                                     double finger_radius_m) {
    FingerCollision hit;
    for (double t = 0.0; t <= t_end_s + 1e-9 && hit.points == 0; t += step_s) {
        const Eigen::Isometry3d X_WL = model.forward(plan.arm, jointsAt(plan, t)), X_LW = X_WL.inverse();
        const auto fingers = fingerSegmentsL(gripperWidthAt(plan, t), finger_radius_m);
        // Only points in the fingers' box in W are transformed and tested (most of the object is
        // far from them most of the time).
        Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
        for (const FingerSegments& f : fingers)
            for (const Eigen::Vector3d* q : {&f.pivot, &f.knuckle, &f.tip}) {
                const Eigen::Vector3d q_W = X_WL * *q;
                lo = lo.cwiseMin(q_W), hi = hi.cwiseMax(q_W);
            }
        lo.array() -= finger_radius_m, hi.array() += finger_radius_m;
        for (const Eigen::Vector3d& p : points_W) {
            if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) continue;
            hit.points += insideFingers(fingers, X_LW * p, finger_radius_m);
        }
        if (hit.points > 0) hit.time_s = t;
    }
    return hit;
}

nlohmann::json planToJson(const Plan& plan) {
    auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
    nlohmann::json waypoints = nlohmann::json::array(), checks = nlohmann::json::array(),
                   attempts = nlohmann::json::array();
    for (const Waypoint& w : plan.waypoints)
        waypoints.push_back({{"name", w.name},
                             {"time_from_start_s", w.time_from_start_s},
                             {"positions_rad", std::vector<double>(w.q.data(), w.q.data() + 6)},
                             {"gripper_width_m", w.gripper_width_m}});
    for (const PlanCheck& c : plan.checks)
        checks.push_back({{"name", c.name},
                          {"ok", c.ok},
                          {"value", c.value},
                          {"limit", c.limit},
                          {"unit", c.unit},
                          {"detail", c.detail}});
    for (const ArmAttempt& a : plan.attempts)
        attempts.push_back(
            {{"arm", armName(a.arm)}, {"reached", a.reached}, {"margin_rad", a.margin_rad}, {"reason", a.reason}});
    return {
        {"format", "grasp-studio-plan"},
        {"version", 1},
        {"arm", armName(plan.arm)},
        {"safe", plan.safe()},
        {"refusal", plan.refusal()},
        {"approach_frame_W", poseToJson(plan.goal.X_WA)},
        {"target_frame_W", poseToJson(plan.goal.X_WT)},
        {"contact_points_W", {vec(plan.goal.c1_W), vec(plan.goal.c2_W)}},
        {"width_m", plan.goal.width_m},
        {"table_plane_W", {{"normal", vec(plan.goal.table.normal_W)}, {"offset", plan.goal.table.offset_m}}},
        {"object", plan.goal.object.empty() ? nlohmann::json() : nlohmann::json(plan.goal.object)},
        {"X_WO", plan.goal.X_WO ? poseToJson(*plan.goal.X_WO) : nlohmann::json()},
        {"joint5_offset_x_m", plan.joint5_offset_x_m},
        {"joint_names", plan.joint_names},
        {"duration_s", plan.duration_s()},
        {"waypoints", waypoints},
        {"gripper",
         {{"width_m", plan.close_width_m},
          {"joint_names",
           {armPrefix(plan.arm).substr(0, 1) + "HAND_JOINT0", armPrefix(plan.arm).substr(0, 1) + "HAND_JOINT1",
            armPrefix(plan.arm).substr(0, 1) + "HAND_JOINT2", armPrefix(plan.arm).substr(0, 1) + "HAND_JOINT3"}},
          {"joint_angles_rad", plan.hand_angles_rad}}},
        {"checks", checks},
        {"arms_tried", attempts},
        {"open_width_m", plan.open_width_m},
        {"pre_approach_m", plan.pre_approach_m},
        {"target_raised_m", plan.target_raised_m},
        {"target_slide_m", plan.target_slide_m},
        {"closes_on_surface", plan.closes_on_surface},
        {"contact_miss_m", plan.contact_miss_m},
        {"tilt_deg", plan.tilt_deg},
        {"swing_deg", plan.swing_deg},
        {"gripper_turned", plan.gripper_turned},
        {"notes", plan.notes},
    };
}

Plan planFromJson(const nlohmann::json& doc, const std::string& file) {
    const JsonReader r(doc, file);
    r.expectFormat("grasp-studio-plan", 1);
    Plan plan;
    const std::string arm = r.string("arm");
    if (arm != "left" && arm != "right") r.fail("arm", "is '" + arm + "', not left or right");
    plan.arm = arm == "left" ? Arm::Left : Arm::Right;
    plan.goal.X_WA = r.pose("approach_frame_W");
    plan.goal.X_WT = r.pose("target_frame_W");
    plan.goal.width_m = r.number("width_m");
    if (r.has("contact_points_W")) {
        const auto& c = r.field("contact_points_W");
        if (!c.is_array() || c.size() != 2) r.fail("contact_points_W", "is not two points");
        for (int i = 0; i < 2; ++i) {
            const nlohmann::json holder = {{"p", c[i]}};
            (i == 0 ? plan.goal.c1_W : plan.goal.c2_W) =
                JsonReader(holder, file, "contact_points_W[" + std::to_string(i) + "]").vector3("p");
        }
    }
    if (r.has("table_plane_W")) {
        const JsonReader t = r.child("table_plane_W");
        plan.goal.table.normal_W = t.vector3("normal").normalized();
        plan.goal.table.offset_m = t.number("offset");
    }
    if (r.has("object") && !r.field("object").is_null()) plan.goal.object = r.string("object");
    if (r.has("X_WO") && !r.field("X_WO").is_null()) plan.goal.X_WO = r.pose("X_WO");
    if (r.has("joint5_offset_x_m")) plan.joint5_offset_x_m = r.number("joint5_offset_x_m");
    const auto& names = r.field("joint_names");
    if (!names.is_array() || names.size() != 6) r.fail("joint_names", "is not the six joints of an arm");
    for (const auto& n : names) {
        if (!n.is_string()) r.fail("joint_names", "holds a non-string");
        plan.joint_names.push_back(n.get<std::string>());
    }
    const auto& wps = r.field("waypoints");
    if (!wps.is_array() || wps.size() < 2) r.fail("waypoints", "needs at least two waypoints");
    double previous_t = -1.0;
    for (size_t i = 0; i < wps.size(); ++i) {
        const JsonReader w(wps[i], file, "waypoints[" + std::to_string(i) + "]");
        Waypoint wp;
        wp.name = w.string("name");
        wp.time_from_start_s = w.number("time_from_start_s");
        if (!(wp.time_from_start_s > previous_t)) w.fail("time_from_start_s", "does not increase");
        previous_t = wp.time_from_start_s;
        const auto& q = w.field("positions_rad");
        if (!q.is_array() || q.size() != 6) w.fail("positions_rad", "is not six joint angles");
        for (int k = 0; k < 6; ++k) {
            if (!q[k].is_number() || !std::isfinite(q[k].get<double>())) w.fail("positions_rad", "holds a non-number");
            wp.q[k] = q[k].get<double>();
        }
        wp.gripper_width_m = w.has("gripper_width_m") ? w.number("gripper_width_m") : 0.0;
        plan.waypoints.push_back(wp);
    }
    const JsonReader g = r.child("gripper");
    plan.close_width_m = g.number("width_m");
    const auto& angles = g.field("joint_angles_rad");
    if (!angles.is_array() || angles.size() != 4) g.fail("joint_angles_rad", "is not four angles");
    for (int k = 0; k < 4; ++k) plan.hand_angles_rad[k] = angles[k].get<double>();
    if (r.has("checks"))
        for (size_t i = 0; i < r.field("checks").size(); ++i) {
            const JsonReader c(r.field("checks")[i], file, "checks[" + std::to_string(i) + "]");
            plan.checks.push_back({c.string("name"), c.field("ok").get<bool>(), c.number("value"), c.number("limit"),
                                   c.string("unit"), c.has("detail") ? c.string("detail") : ""});
        }
    if (r.has("open_width_m")) plan.open_width_m = r.number("open_width_m");
    if (r.has("pre_approach_m")) plan.pre_approach_m = r.number("pre_approach_m");
    if (r.has("target_raised_m")) plan.target_raised_m = r.number("target_raised_m");
    if (r.has("target_slide_m")) plan.target_slide_m = r.number("target_slide_m");
    if (r.has("closes_on_surface")) plan.closes_on_surface = r.field("closes_on_surface").get<bool>();
    if (r.has("contact_miss_m")) plan.contact_miss_m = r.number("contact_miss_m");
    if (r.has("tilt_deg")) plan.tilt_deg = r.number("tilt_deg");
    if (r.has("swing_deg")) plan.swing_deg = r.number("swing_deg");
    if (r.has("gripper_turned")) plan.gripper_turned = r.field("gripper_turned").get<bool>();
    if (r.has("notes"))
        for (const auto& note : r.field("notes"))
            if (note.is_string()) plan.notes.push_back(note.get<std::string>());
    if (r.has("arms_tried"))
        for (const auto& a : r.field("arms_tried"))
            plan.attempts.push_back({a.value("arm", "left") == "left" ? Arm::Left : Arm::Right,
                                     a.value("reached", false), a.value("margin_rad", 0.0), a.value("reason", "")});
    return plan;
}

}  // namespace grasp::robot
