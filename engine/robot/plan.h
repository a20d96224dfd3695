// Motion planning for one grasp (paper IV.B; hiro.md 4): inverse kinematics for the key poses of the
// reach, the timing from the joints' speed limits, and the safety checks a plan must pass before
// anything is dispatched. The trajectory is
//   start -> pre-approach (back along the approach axis) -> approach frame -> target frame
//         -> close the gripper to the grasp width (less a squeeze) -> lift,
// with the straight segments (pre-approach -> target -> lift) subdivided until joint-space
// interpolation stays close to the straight line the gripper should move along.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "core/outcome.h"
#include "robot/gripper.h"
#include "robot/hiro_model.h"
#include "robot/ik.h"

namespace grasp::robot {

/// The table top n . p + offset = 0 in W (n unit, pointing up out of the table; perception's
/// Plane convention, and "offset" in every JSON file).
struct TablePlane {
    Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();
    double offset_m = 0.12;  ///< the demo table top at z_W = -0.12 m
    double heightOf(const Eigen::Vector3d& p_W) const { return normal_W.dot(p_W) + offset_m; }
};

/// The grasp to plan, in W of the scene it is planned in.
struct GraspGoal {
    Eigen::Isometry3d X_WA = Eigen::Isometry3d::Identity();  ///< approach frame (gripper frame G)
    Eigen::Isometry3d X_WT = Eigen::Isometry3d::Identity();  ///< target frame (gripper frame G)
    double width_m = 0.0;                                    ///< grasp width W between C1 and C2
    Eigen::Vector3d c1_W = Eigen::Vector3d::Zero(), c2_W = Eigen::Vector3d::Zero();
    TablePlane table;
    std::string object;                     ///< the object's name (assets/objects), where known
    std::optional<Eigen::Isometry3d> X_WO;  ///< its pose in this scene, where a marker was seen
    /// The object's surface in W, where known (not written to plan.json): the reach stops short of
    /// pushing a finger through it.
    std::vector<Eigen::Vector3d> object_points_W;
};

struct PlanOptions {
    ArmChoice arm = ArmChoice::Auto;
    HiroModelOptions model;
    IkOptions ik;
    double pre_approach_m = 0.10;  ///< pre-approach pose: this far back along the approach axis
    /// Where the arm cannot reach so far back (close to HIRO's chest, low over the table), shorter
    /// distances are tried down to this one, and the plan says so in its notes.
    double min_pre_approach_m = 0.04;
    double lift_m = 0.10;                 ///< lift along the table normal after closing
    double open_width_m = 0.100;          ///< the hand's width while reaching (HandOpen), widened to W + 2 cm if needed
    double squeeze_m = 0.005;             ///< the gripper closes to W minus this (it holds by pressing)
    double speed_fraction = 0.5;          ///< segments are timed at this fraction of each joint's speed limit
    double min_segment_s = 0.5;           ///< no segment is shorter
    double hand_close_s = 1.0;            ///< time the servo hand takes to close
    double max_line_deviation_m = 0.003;  ///< straight segments are subdivided until closer than this
    double finger_clearance_m = 0.003;    ///< fingers stay at least this far above the table top
    double finger_half_thickness_m = 0.006;  ///< a finger's extent beyond its pad face (the open hand's lower finger)
    double min_open_gap_m = 0.005;           ///< the open hand clears W by at least this on each side
    /// Where the grasp as mapped is unreachable or unsafe, the approach is tilted about the target
    /// (about the horizontal axis across the approach, downward first) in these steps up to the
    /// maximum, and the first safe plan is taken (a side grasp low over the table keeps the wrist
    /// up this way). 0 turns the search off.
    double tilt_step_deg = 5.0;
    /// With the object's surface known, the target moves back along the approach (in 2.5 mm steps,
    /// at most this far) until the open fingers slide in without passing through the object: Table I
    /// puts the target at the candidates' far extreme, deeper than the fingers reach on a tall object.
    /// Never further back than the approach frame. A box held low on its sides, about as long as
    /// the hand opens, is taken up to 7 cm higher instead, where the sloping finger links clear its
    /// top edge.
    double max_retreat_m = 0.09;
    double finger_radius_m = kFingerRadiusM;  ///< a finger as a capsule of this radius (as the sim has it)
    double max_tilt_deg = 30.0;
    /// Where no tilt gives a good plan either, an approach that is not vertical is swung about the
    /// table's normal through the same point, in these steps up to the maximum (0: off).
    double swing_step_deg = 10.0;
    double max_swing_deg = 30.0;
    /// With the object's surface known, the pads close on the material found between them (the
    /// pad's extent as the sim has it), searched this far beyond the mapped width on each side.
    double pinch_search_m = 0.010;
    /// A plan whose closed pads end further than this from the line C1-C2 is not taken while
    /// tilting the approach finds one that does (the sim's tolerance).
    double contact_tolerance_m = 0.010;
    double grip_tolerance_m = 0.004;  ///< mapped pads this near the material on both sides already grip it (the sim's)
    double pad_half_length_m = kPadHalfLengthM;
    double pad_half_width_m = kPadHalfWidthM;
    double link_clearance_m = 0.03;  ///< arm link axes stay this far above it (the links' half thickness)
};

/// One check written into plan.json: its figure and the limit it was held to.
struct PlanCheck {
    std::string
        name;  ///< "joint_limits", "speed_limits", "finger_table_clearance", "link_table_clearance", "fingers_clear_object", "pads_close_on_object", ...
    bool ok = false;
    double value = 0.0;  ///< the figure (units in `unit`)
    double limit = 0.0;  ///< the bound it is compared with
    std::string unit;
    std::string detail;  ///< where the figure occurs (joint, waypoint, link)
};

struct Waypoint {
    std::string name;  ///< start, pre_approach, approach, target, close, lift (subdivisions: "target 2/3")
    double time_from_start_s = 0.0;
    ArmJoints q = ArmJoints::Zero();
    double gripper_width_m = 0.0;  ///< the hand's commanded width at this waypoint
};

/// What was tried for one arm (shown when the plan is refused, and in plan.json).
struct ArmAttempt {
    Arm arm = Arm::Left;
    bool reached = false;
    double margin_rad = 0.0;  ///< smallest joint-limit margin over the key poses
    std::string reason;       ///< why this arm does not reach, empty when it does
};

struct Plan {
    Arm arm = Arm::Left;
    GraspGoal goal;
    std::vector<std::string> joint_names;  ///< xARM_JOINT0..5
    std::vector<Waypoint> waypoints;
    double close_width_m = 0.0;               ///< the width the gripper closes to (W - squeeze, clamped)
    std::array<double, 4> hand_angles_rad{};  ///< xHAND_JOINT0..3 for close_width_m
    std::vector<PlanCheck> checks;
    std::vector<ArmAttempt> attempts;
    double joint5_offset_x_m = -0.040;  ///< the model setting it was planned with
    double open_width_m = 0.0;          ///< the hand's width while reaching
    double pre_approach_m = 0.0;        ///< the pre-approach distance used
    double target_raised_m = 0.0;       ///< how far the target was moved back so the fingers clear the table
    /// How far the target slid along the closing axis so the pads close on the object's surface.
    double target_slide_m = 0.0;
    /// The pads close on object material found between them (false: no surface known, or none there).
    bool closes_on_surface = false;
    /// The larger distance of the closed pads from the line C1-C2 (moved back with the target), m.
    double contact_miss_m = 0.0;
    double tilt_deg = 0.0;   ///< the approach tilt applied (negative: downward)
    double swing_deg = 0.0;  ///< the approach swung about the table's normal (positive: anticlockwise from above)
    /// The gripper is turned half a turn about the approach axis: pad 1 closes on C2, pad 2 on C1.
    bool gripper_turned = false;
    std::vector<std::string> notes;  ///< what the planner changed from the request, and why

    bool safe() const;
    /// The first failed check as a sentence, empty when safe().
    std::string refusal() const;
    double duration_s() const { return waypoints.empty() ? 0.0 : waypoints.back().time_from_start_s; }
};

/// A plan, or why there is none (no arm reaches: each arm's reason).
struct PlanResult {
    Outcome<Plan> plan;
    std::vector<ArmAttempt> attempts;  ///< each arm tried, also when none reaches
};

/// Plans the grasp for the chosen arm, or for `auto` the arm that reaches with the larger joint-limit
/// margin. Two adjustments keep the hand off the table, each written into the notes: a target that
/// would put the closed fingertips under the table top is moved back along a downward approach,
/// and the open width is narrowed where the closing axis is vertical. A plan is returned even
/// when a check fails (plan.safe() says so; dispatch refuses it); no plan only when inverse
/// kinematics fails for every arm tried. Throws InputError for a goal wider than the gripper opens.
PlanResult planGrasp(const HiroModel& model, const GraspGoal& goal, const PlanOptions& options = {});

/// The arm's joint positions at time t (linear interpolation between waypoints, as the
/// controllers do), and the hand's width.
ArmJoints jointsAt(const Plan& plan, double t_s);
double gripperWidthAt(const Plan& plan, double t_s);

/// Object points (W) inside a finger (capsules of `finger_radius_m`) along the plan from its start
/// to `t_end_s`, sampled every `step_s` as the controllers interpolate: the count at the first
/// sample that has any, and its time. The planner's fingers_clear_object check and the sim's
/// "a finger passes through the object" are this one test.
struct FingerCollision {
    int points = 0;
    double time_s = -1.0;  ///< -1: none
};
FingerCollision fingersThroughObject(const HiroModel& model, const Plan& plan,
                                     const std::vector<Eigen::Vector3d>& points_W, double t_end_s, double step_s,
                                     double finger_radius_m);

/// plan.json (interfaces.md).
nlohmann::json planToJson(const Plan& plan);
/// Reads plan.json; InputError names the file and field.
Plan planFromJson(const nlohmann::json& doc, const std::string& file);

}  // namespace grasp::robot
