// `dispatch --to sim`: executes a plan kinematically against the object's real geometry (its mesh
// from assets/objects at the plan's X_WO) and reports whether the grasp would work: the finger pads
// end at the contact points, the object lies between them and is pressed from both sides, no finger
// passes through the object on the way in, and the object comes up with the lift.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include <nlohmann/json.hpp>

#include "dispatch/dispatch.h"
#include "robot/hiro_model.h"
#include "robot/plan.h"

namespace grasp::dispatch {

struct SimOptions {
    double contact_tolerance_m = 0.010;              ///< a pad centre this close to the line C1-C2 ends on the contacts
    double grip_tolerance_m = 0.004;                 ///< the object must reach this close to each closed pad's face
    double finger_radius_m = robot::kFingerRadiusM;  ///< a finger as a capsule (collision on the way in)
    double pad_half_length_m = robot::kPadHalfLengthM;  ///< the distal pad along the fingers
    double pad_half_width_m = robot::kPadHalfWidthM;    ///< ... and across them
    double sample_spacing_m = 0.002;                    ///< object surface sampled this densely
    double time_step_s = 0.02;                          ///< the trajectory is checked this often
};

struct SimResult {
    bool ok = false;
    std::string summary;                        ///< one line: success, or the first thing that went wrong
    double c1_error_m = 0.0, c2_error_m = 0.0;  ///< closed pad centres from C1, C2
    double off_contact_line_m = 0.0;            ///< the larger of their distances from the line C1-C2
    bool object_known = false;                  ///< the plan names an object and its pose
    int object_points_between = 0;              ///< object surface samples between the closed pads
    double gap_c1_m = 0.0, gap_c2_m = 0.0;      ///< the object's distance from each pad face (negative: pressed in)
    int collision_points = 0;                   ///< object samples a finger passes through before closing
    double collision_time_s = -1.0;             ///< when the first of them happens
    double lifted_m = 0.0;                      ///< the object's rise with the lift when it is held
    std::vector<std::string> failures;          ///< each check that failed, as a sentence
};

/// Runs the plan. Throws InputError when the plan's object mesh cannot be read.
SimResult simulatePlan(const robot::HiroModel& model, const robot::Plan& plan, const SimOptions& options = {});

/// The sim target's report of a run: one line per finding.
DispatchReport simulationReport(const SimResult& result);

/// The `sim` target: the checks every target makes (an unsafe plan throws PlanRefusedError), then
/// simulatePlan; the report holds one line per finding. `result` receives the figures.
DispatchReport dispatchToSim(const robot::HiroModel& model, const robot::Plan& plan, SimResult* result = nullptr,
                             const SimOptions& options = {});
nlohmann::json simResultToJson(const SimResult& result);

/// The object's surface, sampled (deterministically) `spacing` apart, in O, from assets/objects/NAME.ply.
std::vector<Eigen::Vector3d> objectSurfaceSamples(const std::string& object, double spacing_m);

}  // namespace grasp::dispatch
