#include "pipeline/observe_demonstration.h"

#include <algorithm>

#include "core/errors.h"
#include "core/format.h"
#include "grasp/grasp_types.h"
#include "pipeline/plan_in_scene.h"

namespace grasp::pipeline {
namespace {

using Kind = ObservationNote::Kind;

// The type's hand model: fitted to the arriving hand, it gives the fingers nearer than the sensor's
// range their depth and ends the approach where the camera cannot see the hand's nearest part.
void refineByHandModel(const rgbd::RecordingReader& recording, const DemonstrationOptions& options,
                       DemonstrationObservation& d) {
    perception::HandModelApproachOptions model_options = options.hand_model;
    model_options.observe = options.observe;
    d.hand_model = perception::refineApproachEndByHandModel(recording, d.observation, d.recognition->human_type,
                                                            model_options);
    if (!d.hand_model) return;
    if (!d.hand_model->depth_frames.empty())
        d.notes.push_back({Kind::Correction, perception::nearRangeDepthNote(*d.hand_model)});
    if (d.observation.approach_end_by_hand_model)
        d.notes.push_back(
            {Kind::Correction,
             formatText("the hand's nearest part is hidden (%.0f mm behind what the camera sees): the type "
                        "%d hand model ends the approach at frame %d",
                        d.hand_model->nearest_behind_m * 1000, d.hand_model->human_type,
                        d.observation.approach_end_frame)});
}

void recognise(const rgbd::RecordingReader& recording, const DemonstrationOptions& options,
               const handpose::Recogniser& recogniser, DemonstrationObservation& d) {
    d.recognition = recognisePreGrasp(recording, d.observation, recogniser, options.recognition);
    if (!d.recognition) {
        d.notes.push_back({Kind::Warning, "no pre-grasp recognition: " + d.recognition.reason()});
        return;
    }
    d.notes.push_back(
        {Kind::Info, formatText("pre-grasp type %s (robot type %d), nearest sample %lld at %.3f",
                                d.recognition->label.c_str(), d.recognition->robot_type,
                                static_cast<long long>(d.recognition->neighbour_id), d.recognition->distance)});
    refineByHandModel(recording, options, d);
}

void findObjectPose(const rgbd::RecordingReader& recording, DemonstrationObservation& d) {
    d.object_pose = objectPoseOfDemonstration(recording, d.observation);
    if (!d.object_pose) {
        d.notes.push_back({Kind::Warning, "no object pose: " + d.object_pose.reason()});
        return;
    }
    const perception::ObjectPose& pose = *d.object_pose;
    const Eigen::Vector3d p_WO = pose.X_WO.translation();
    d.notes.push_back(
        {Kind::Info,
         formatText("object %s (marker %d) at [%.3f %.3f %.3f] m, yaw %.1f deg, from %d frames", pose.object.c_str(),
                    pose.marker_id, p_WO.x(), p_WO.y(), p_WO.z(), pose.yaw_deg, pose.frames_used)});
}

}  // namespace

std::vector<std::string> DemonstrationObservation::notesOf(std::initializer_list<ObservationNote::Kind> kinds) const {
    std::vector<std::string> out;
    for (const ObservationNote& n : notes)
        if (std::find(kinds.begin(), kinds.end(), n.kind) != kinds.end()) out.push_back(n.text);
    return out;
}

DemonstrationObservation observeDemonstration(const rgbd::RecordingReader& recording,
                                              const DemonstrationOptions& options,
                                              const handpose::Recogniser* recogniser,
                                              const rgbd::ProgressFn& progress) {
    bool cancelled = false;
    const rgbd::ProgressFn observing = [&](int done, int total) {
        cancelled = progress && !progress(done, total);
        return !cancelled;
    };
    DemonstrationObservation d;
    d.observation = perception::observeRecording(recording, options.observe, observing);
    if (cancelled || !d.ok()) return d;
    if (!d.observation.near_range_warning.empty()) d.notes.push_back({Kind::Warning, d.observation.near_range_warning});
    if (d.observation.contacts_nearest_hand)
        d.notes.push_back({Kind::Info, formatText("the hand hides no part of the object from the camera: the "
                                                  "contact candidates are the %d object points nearest the "
                                                  "resting hand",
                                                  d.observation.contact_count)});
    if (recogniser) recognise(recording, options, *recogniser, d);
    findObjectPose(recording, d);
    return d;
}

nlohmann::json observationFileJson(const DemonstrationObservation& d) {
    nlohmann::json j = perception::observationToJson(d.observation);
    addObjectPoseToJson(d.object_pose.optional(), j);
    if (d.recognition) addRecognitionToJson(*d.recognition, j);
    if (d.hand_model) j["hand_model"] = perception::handModelApproachToJson(*d.hand_model);
    return j;
}

grasping::MappingInput mappingInputOf(const DemonstrationObservation& d, const std::string& source,
                                      int human_type_override) {
    const perception::Observation& o = d.observation;
    auto fail = [&](const std::string& why) { throw InputError(source + ": " + why); };
    if (!d.ok()) fail(o.message);
    grasping::MappingInput in;
    in.source = source;
    for (const perception::HandObservation& h : o.track) in.track_W.push_back({h.frame, h.centroid_W});
    if (o.approach_end_frame < 0) fail("the approach never ended");
    in.approach_end_frame = o.approach_end_frame;
    in.line_frames = o.approach_line_frames;
    std::sort(in.line_frames.begin(), in.line_frames.end());
    in.track_unreliable = o.approach_track_unreliable;
    if (human_type_override > 0) {
        grasping::checkHumanType(human_type_override);
        in.human_type = human_type_override;
    } else {
        if (!d.recognition) fail("no pre-grasp type was recognised (" + d.recognition.reason() + "; give one)");
        in.human_type = d.recognition->human_type;
        if (in.human_type < 1 || in.human_type > 9)
            fail("the recognised label '" + d.recognition->label + "' is not a type 1..9 (give one)");
    }
    if (o.contact_count <= 0) fail("no contact candidates: the hand covered no part of the object");
    in.candidates_W = {o.contact_min_W, o.contact_max_W};
    if (d.object_pose) {
        in.X_WO = d.object_pose->X_WO;
        in.object = d.object_pose->object;
    }
    const double n = o.table_W.normal.norm();
    if (!(n > 0.5)) fail("the table's normal is not a unit vector");
    in.table_plane_W = Eigen::Vector4d(o.table_W.normal.x() / n, o.table_W.normal.y() / n, o.table_W.normal.z() / n,
                                       o.table_W.offset / n);
    return in;
}

}  // namespace grasp::pipeline
