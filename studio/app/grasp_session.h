// The grasp made from the open recording's observation (paper IV): the mapping with the operator's
// undoable settings, HIRO's plan and its playback, and dispatch to sim, files or ROS. The engine does
// the work (engine/grasp, engine/robot, engine/dispatch); this keeps the results, the undo history
// and the log lines.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "app/background_task.h"
#include "app/log_buffer.h"
#include "app/observation_session.h"
#include "grasp/mapping.h"
#include "pipeline/reachability.h"
#include "robot/hiro_model.h"
#include "robot/plan.h"

namespace grasp::studio {

/// What the operator sets on top of the observation when mapping it; every change is one undoable
/// edit (GraspSession::editMapping).
struct MappingSettings {
    int human_type_override = 0;  ///< 1..9, or 0: the recognised type
    /// The target frame moved along its own x, y, z axes (millimetres); C1 and C2 move with it, the
    /// approach frame stays where the hand was.
    Eigen::Vector3d target_nudge_mm = Eigen::Vector3d::Zero();
    grasping::MappingMode mode = grasping::MappingMode::Paper;
    bool operator==(const MappingSettings& o) const {
        return human_type_override == o.human_type_override && target_nudge_mm == o.target_nudge_mm && mode == o.mode;
    }
    bool operator!=(const MappingSettings& o) const { return !(*this == o); }
};

/// One line of the dispatch log: what was sent where, and what came back.
struct DispatchRecord {
    std::string target;  ///< "sim", "file:DIR" or "ros"
    bool sent = false;   ///< false: refused or failed, nothing went out (sim: the simulated grasp failed)
    std::string message;
    std::vector<std::string> details;  ///< the report's further lines (each point, the hand's widths), for the log
};

class GraspSession {
public:
    GraspSession(LogBuffer& log, const ObservationSession& observation) : log_(log), observation_(observation) {}
    ~GraspSession();

    /// Forgets the mapping and plan; `keep_settings` keeps the operator's settings and their history
    /// (the same recording observed again), otherwise they go too (another recording).
    void reset(bool keep_settings);

    // --- Mapping (paper IV.A) -------------------------------------------------------------------
    /// Maps the observation with the current settings (Table I; the recognised or overridden type).
    /// An observation with no result, no type or no line gives no mapping; the reason goes to the log
    /// and mappingReason(). Clears the plan.
    void mapObservation();
    const std::optional<grasping::GraspMapping>& mapping() const { return mapping_; }
    const std::string& mappingReason() const { return mapping_reason_; }
    const MappingSettings& mappingSettings() const { return mapping_settings_; }
    /// The human type mapping uses: the override, else the recognised one, else 0.
    int mappingHumanType() const;
    /// One undoable edit of the settings (`what` names it in the log); maps again when mapped before.
    void editMapping(const MappingSettings& settings, const std::string& what);
    void setHumanTypeOverride(int human_type);   ///< 1..9, or 0 for the recognised type
    void nudgeTarget(int axis, double step_mm);  ///< axis 0, 1, 2: x, y, z of the target frame
    void setMappingMode(grasping::MappingMode mode);
    void undoMapping();
    void redoMapping();
    bool canUndoMapping() const { return !mapping_undo_.empty(); }
    bool canRedoMapping() const { return !mapping_redo_.empty(); }

    // --- Plan and dispatch (paper IV.B) ---------------------------------------------------------
    /// Plans the mapped grasp for HIRO (arm auto, left or right), over the observed table plane.
    /// No plan when no arm reaches (planReason() and the log say why); an unsafe plan is kept, shown
    /// with its failed checks, and refused by dispatch.
    void planMapped(robot::ArmChoice arm);
    const std::optional<robot::Plan>& plan() const { return plan_; }
    const std::string& planReason() const { return plan_reason_; }
    const std::vector<robot::ArmAttempt>& planAttempts() const { return plan_attempts_; }
    /// HIRO's model, loaded by the first plan; null before (or when it failed to load).
    const robot::HiroModel* robotModel() const { return robot_model_ ? &*robot_model_ : nullptr; }
    /// Plan playback: the time along the plan at which the 3D view poses HIRO (s), separate from the
    /// recording's timeline.
    double planTime() const { return plan_time_s_; }
    void setPlanTime(double t_s);
    bool planPlaying() const { return plan_playing_; }
    void setPlanPlaying(bool playing);
    void advancePlanPlayback(double dt_s);
    /// Sends the plan to `target` ("sim", "file:DIR" or "ros"; dispatch::send); the studio asks for
    /// confirmation before anything but sim. Unsafe plans are refused for every target but sim. The
    /// outcome goes to dispatchLog() and the log: at once, but for ros, which runs off the UI thread
    /// (it waits seconds for the master and the controller) and lands with pollDispatch().
    void dispatchPlan(const std::string& target);
    bool dispatching() const { return dispatching_ != nullptr; }
    void pollDispatch();
    void waitForDispatch();
    const std::vector<DispatchRecord>& dispatchLog() const { return dispatch_log_; }
    /// The folder file: dispatch writes to by default (the document sets it with the project and
    /// recording: the project's dispatch/<recording>).
    const std::filesystem::path& defaultDispatchDir() const { return default_dispatch_dir_; }
    void setDefaultDispatchDir(std::filesystem::path dir) { default_dispatch_dir_ = std::move(dir); }

    // --- Where on the table the grasp can be reproduced ------------------------------------------
    /// Sweeps the mapped grasp over the table (pipeline::reachabilityMap with `options`) off the UI
    /// thread; needs the object's pose from its marker. pollSweep() takes the map when it is done;
    /// cancelSweep() stops it (the poses done so far are kept, marked incomplete). A new mapping or
    /// recording drops the map: it belongs to the grasp it was swept for.
    void sweepTable(const pipeline::ReachabilityOptions& options = pipeline::ReachabilityOptions{});
    bool sweeping() const { return sweeping_ != nullptr; }
    std::pair<int, int> sweepProgress() const { return sweeping_ ? sweeping_->progress() : std::pair<int, int>{0, 0}; }
    void cancelSweep();
    void pollSweep();
    void waitForSweep();
    const std::optional<pipeline::ReachabilityMap>& reachability() const { return reachability_; }

private:
    void finishDispatch(DispatchRecord record);
    void resetPlan();
    void applyMappingSettings(const MappingSettings& settings);

    LogBuffer& log_;
    const ObservationSession& observation_;
    std::optional<grasping::GraspMapping> mapping_;
    std::string mapping_reason_;
    MappingSettings mapping_settings_;
    std::vector<std::pair<MappingSettings, std::string>> mapping_undo_,
        mapping_redo_;  ///< settings before / after, what
    std::optional<robot::HiroModel> robot_model_;
    std::optional<robot::Plan> plan_;
    std::string plan_reason_;
    std::vector<robot::ArmAttempt> plan_attempts_;
    double plan_time_s_ = 0.0;
    bool plan_playing_ = false;
    std::vector<DispatchRecord> dispatch_log_;
    std::unique_ptr<BackgroundTask<DispatchRecord>> dispatching_;
    std::filesystem::path default_dispatch_dir_ = "dispatch/plan";
    std::optional<pipeline::ReachabilityMap> reachability_;
    std::unique_ptr<BackgroundTask<pipeline::ReachabilityMap>> sweeping_;
};

}  // namespace grasp::studio
