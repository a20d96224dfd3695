#include "app/grasp_session.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/errors.h"
#include "core/format.h"
#include "dispatch/send.h"
#include "pipeline/plan_in_scene.h"

namespace fs = std::filesystem;

namespace grasp::studio {
namespace {

std::string vec3(const Eigen::Vector3d& v) { return formatText("[%.3f %.3f %.3f]", v.x(), v.y(), v.z()); }

}  // namespace

void GraspSession::resetPlan() {
    plan_.reset();
    plan_reason_.clear();
    plan_attempts_.clear();
    plan_time_s_ = 0.0;
    plan_playing_ = false;
}

GraspSession::~GraspSession() = default;  // the task's destructor cancels it and waits

void GraspSession::reset(bool keep_settings) {
    mapping_.reset();
    mapping_reason_.clear();
    resetPlan();
    sweeping_.reset();  // cancels and waits
    reachability_.reset();
    if (!keep_settings) {
        mapping_settings_ = {};
        mapping_undo_.clear();
        mapping_redo_.clear();
    }
}

int GraspSession::mappingHumanType() const {
    if (mapping_settings_.human_type_override > 0) return mapping_settings_.human_type_override;
    return observation_.recognition() ? observation_.recognition()->human_type : 0;
}

void GraspSession::mapObservation() {
    const bool had_plan = plan_.has_value();
    reset(true);
    if (had_plan) log_.info("the mapping changed: plan it again");
    auto fail = [&](const std::string& reason) {
        mapping_reason_ = reason;
        log_.warning("no mapping: " + reason);
    };
    const pipeline::DemonstrationObservation* observed = observation_.result();
    if (!observed) return fail("observe the recording first");
    if (!observed->ok()) return fail(observed->observation.message);
    const int human_type = mappingHumanType();
    if (human_type < 1 || human_type > 9)
        return fail(observed->recognition
                        ? "the recognised label '" + observed->recognition->label + "' is not a type 1..9: override it"
                        : "no pre-grasp type: open a database and observe again, or override the type");
    try {
        const std::string source = observation_.recordingPath().string() + " (observation)";
        const grasping::MappingInput input = pipeline::mappingInputOf(*observed, source, human_type);
        grasping::MappingOptions options;
        options.mode = mapping_settings_.mode;
        const grasping::MappingResult r = grasping::mapGrasp(input, options);
        if (!r) return fail(r.reason());
        grasping::GraspMapping g = *r;
        // The operator's nudge, along the target frame's own axes; the contacts move with the gripper.
        const Eigen::Vector3d d_W = g.X_WT.linear() * (mapping_settings_.target_nudge_mm / 1000.0);
        g.X_WT.translation() += d_W;
        g.c1_W += d_W;
        g.c2_W += d_W;
        mapping_ = g;
        log_.info(formatText("mapped (%s mode): human type %d -> robot type %d, width %.1f mm, target ",
                             grasping::modeName(g.mode).c_str(), g.human_type, g.robot_type, 1000.0 * g.width_m) +
                  vec3(g.X_WT.translation()) + " m, approach " + vec3(g.X_WA.linear().col(0)));
    } catch (const InputError& e) {
        fail(e.what());
    }
}

void GraspSession::applyMappingSettings(const MappingSettings& settings) {
    const bool remap = mapping_.has_value() || !mapping_reason_.empty();
    mapping_settings_ = settings;
    if (remap) mapObservation();
}

void GraspSession::editMapping(const MappingSettings& settings, const std::string& what) {
    if (settings == mapping_settings_) return;
    mapping_undo_.emplace_back(mapping_settings_, what);
    mapping_redo_.clear();
    log_.info("mapping: " + what);
    applyMappingSettings(settings);
}

void GraspSession::setHumanTypeOverride(int human_type) {
    if (human_type < 0 || human_type > 9)
        throw InputError("human type " + std::to_string(human_type) + " is not within 1..9");
    MappingSettings s = mapping_settings_;
    s.human_type_override = human_type;
    editMapping(s, human_type ? "type " + std::to_string(human_type) + " instead of the recognised one"
                              : "the recognised type");
}

void GraspSession::nudgeTarget(int axis, double step_mm) {
    if (axis < 0 || axis > 2) throw InputError("axis " + std::to_string(axis) + " is not 0, 1 or 2 (x, y, z)");
    MappingSettings s = mapping_settings_;
    s.target_nudge_mm[axis] += step_mm;
    editMapping(s, formatText("target nudged %+.0f mm along its %c (now %+.0f, %+.0f, %+.0f mm)", step_mm, "xyz"[axis],
                              s.target_nudge_mm.x(), s.target_nudge_mm.y(), s.target_nudge_mm.z()));
}

void GraspSession::setMappingMode(grasping::MappingMode mode) {
    MappingSettings s = mapping_settings_;
    s.mode = mode;
    editMapping(s, grasping::modeName(mode) + " mode");
}

void GraspSession::undoMapping() {
    if (mapping_undo_.empty()) {
        log_.warning("nothing to undo in the mapping");
        return;
    }
    auto [before, what] = mapping_undo_.back();
    mapping_undo_.pop_back();
    mapping_redo_.emplace_back(mapping_settings_, what);
    log_.info("undo: " + what);
    applyMappingSettings(before);
}

void GraspSession::redoMapping() {
    if (mapping_redo_.empty()) {
        log_.warning("nothing to redo in the mapping");
        return;
    }
    auto [after, what] = mapping_redo_.back();
    mapping_redo_.pop_back();
    mapping_undo_.emplace_back(mapping_settings_, what);
    log_.info("redo: " + what);
    applyMappingSettings(after);
}

void GraspSession::planMapped(robot::ArmChoice arm) {
    resetPlan();
    if (!mapping_) {
        plan_reason_ = "map the observation first";
        log_.warning("no plan: " + plan_reason_);
        return;
    }
    try {
        if (!robot_model_) robot_model_ = robot::HiroModel::load();
        // The grasp where it was demonstrated (no other scene): the pipeline's goal, with the
        // observed table top the mapping carries.
        const Outcome<robot::GraspGoal> goal = pipeline::goalInScene(*mapping_, nullptr);
        if (!goal) {
            plan_reason_ = goal.reason();
            log_.warning("no plan: " + goal.reason());
            return;
        }
        robot::PlanOptions options;
        options.arm = arm;
        robot::PlanResult r = robot::planGrasp(*robot_model_, *goal, options);
        plan_attempts_ = r.attempts;
        if (!r.plan) {
            plan_reason_ = r.plan.reason();
            log_.warning("no plan: " + r.plan.reason());
            return;
        }
        plan_ = std::move(*r.plan);
        log_.info(formatText("planned for the %s arm: %zu waypoints, %.2f s, closing to %.1f mm",
                             robot::armName(plan_->arm).c_str(), plan_->waypoints.size(), plan_->duration_s(),
                             1000.0 * plan_->close_width_m));
        if (!plan_->safe()) log_.warning("the plan is unsafe and will not be dispatched: " + plan_->refusal());
    } catch (const InputError& e) {
        plan_reason_ = e.what();
        log_.error(std::string("no plan: ") + e.what());
    }
}

void GraspSession::setPlanTime(double t_s) { plan_time_s_ = plan_ ? std::clamp(t_s, 0.0, plan_->duration_s()) : 0.0; }

void GraspSession::setPlanPlaying(bool playing) {
    plan_playing_ = playing && plan_.has_value();
    // Play from the start again once the end was reached.
    if (plan_playing_ && plan_time_s_ >= plan_->duration_s()) plan_time_s_ = 0.0;
}

void GraspSession::advancePlanPlayback(double dt_s) {
    if (!plan_playing_ || !plan_) return;
    plan_time_s_ += dt_s;
    if (plan_time_s_ >= plan_->duration_s()) {
        plan_time_s_ = plan_->duration_s();
        plan_playing_ = false;  // stop at the end: the operator looks at the lifted grasp
    }
}

void GraspSession::finishDispatch(DispatchRecord record) {
    if (record.sent) log_.info("dispatched to " + record.target + ": " + record.message);
    else log_.warning("not dispatched to " + record.target + ": " + record.message);
    for (const auto& line : record.details) log_.info("  " + line);
    dispatch_log_.push_back(std::move(record));
}

namespace {

// Sends a plan to a target; what came back, or why nothing went out. The studio simulates a refused
// plan too (the operator sees why it would fail); nothing else takes it.
DispatchRecord sendPlan(const robot::Plan& plan, const dispatch::DispatchTarget& target, const std::string& name) {
    DispatchRecord record;
    record.target = name;
    try {
        dispatch::SendOptions options;
        options.simulate_refused_plans = true;
        const dispatch::SendResult result = dispatch::send(plan, target, options);
        const std::vector<std::string>& lines = result.report.lines;
        record.sent = result.succeeded();
        if (result.sim) {
            record.message = result.sim->summary;
        } else {
            record.message = lines.empty() ? std::string("done") : lines.front();
            record.details.assign(lines.size() > 1 ? lines.begin() + 1 : lines.end(), lines.end());
        }
    } catch (const dispatch::PlanRefusedError& e) {
        record.message = std::string("refused: ") + e.what();
    } catch (const InputError& e) {
        record.message = e.what();
    } catch (const UnavailableError& e) {
        record.message = e.what();
    }
    return record;
}

}  // namespace

void GraspSession::pollDispatch() {
    if (dispatching_ && dispatching_->done()) {
        const auto task = std::move(dispatching_);
        finishDispatch(task->take());
    }
}

void GraspSession::waitForDispatch() {
    if (dispatching_) dispatching_->wait();
    pollDispatch();
}

void GraspSession::dispatchPlan(const std::string& target_text) {
    DispatchRecord record;
    record.target = target_text;
    dispatch::DispatchTarget target;
    try {
        target = dispatch::parseDispatchTarget(target_text, "target");
    } catch (const InputError& e) {
        record.message = e.what();
        return finishDispatch(record);
    }
    if (dispatching_) {
        record.message = "still sending to " + dispatching_->what();
        return finishDispatch(record);
    }
    if (!plan_) {
        record.message = "there is no plan" + (plan_reason_.empty() ? std::string() : ": " + plan_reason_);
        return finishDispatch(record);
    }
    if (target.kind != dispatch::TargetKind::Sim && !plan_->safe()) {
        record.message = "the plan is unsafe: " + plan_->refusal();
        return finishDispatch(record);
    }
    if (target.kind == dispatch::TargetKind::Ros) {
        // Waiting for the master and the controller's subscriber takes seconds: off the UI thread,
        // with a copy of the plan (the operator may plan again meanwhile).
        log_.info("sending to ros...");
        dispatching_ = std::make_unique<BackgroundTask<DispatchRecord>>(
            target_text, [plan = *plan_, target, target_text](const BackgroundTask<DispatchRecord>::Progress&) {
                return sendPlan(plan, target, target_text);
            });
        return;
    }
    finishDispatch(sendPlan(*plan_, target, target_text));
}


void GraspSession::sweepTable(const pipeline::ReachabilityOptions& options) {
    if (sweeping_) return;
    if (!mapping_) {
        log_.warning("no sweep: map the observation first");
        return;
    }
    if (!mapping_->X_WO) {
        log_.warning(
            "no sweep: no marker was seen in the demonstration, so the grasp cannot be carried over the table");
        return;
    }
    reachability_.reset();
    // The task works on its own copies and its own HIRO model (KDL's chains keep joint state).
    const grasping::GraspMapping grasp = *mapping_;
    sweeping_ = std::make_unique<BackgroundTask<pipeline::ReachabilityMap>>(
        "sweeping the table", [grasp, options](const BackgroundTask<pipeline::ReachabilityMap>::Progress& progress) {
            const robot::HiroModel model = robot::HiroModel::load(options.plan.model);
            return pipeline::reachabilityMap(model, grasp, options, progress);
        });
    log_.info("sweeping the grasp over the table");
}

void GraspSession::cancelSweep() {
    if (sweeping_) sweeping_->cancel();
}

void GraspSession::pollSweep() {
    if (!sweeping_ || !sweeping_->done()) return;
    const auto task = std::move(sweeping_);
    try {
        reachability_ = task->take();
        const pipeline::ReachabilityMap& m = *reachability_;
        log_.info("reachability: held at " + std::to_string(m.held()) + " of " + std::to_string(m.poses.size()) +
                  " poses" + (m.complete ? "" : " (stopped before the end)"));
    } catch (const std::exception& e) {
        log_.error(std::string("reachability: ") + e.what());
    }
}

void GraspSession::waitForSweep() {
    if (sweeping_) sweeping_->wait();
    pollSweep();
}

}  // namespace grasp::studio
