// One demonstration observed end to end, the one composition the CLI's observe, the studio and teach
// share: the hand's track, stages and contact candidates (perception/observer.h), the object's pose
// from its marker, the pre-grasp type (recognise_pre_grasp.h) and the recognised type's hand model
// where the camera cannot see the hand's nearest part or the hand came nearer than the sensor's range
// (perception/hand_model_approach.h). The recording's frames are decoded once for all of it.
#pragma once

#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "grasp/mapping.h"
#include "handpose/recogniser.h"
#include "perception/hand_model_approach.h"
#include "perception/object_pose.h"
#include "perception/observer.h"
#include "pipeline/recognise_pre_grasp.h"
#include "rgbd/recording.h"

namespace grasp::pipeline {

struct DemonstrationOptions {
    perception::ObserveOptions observe;
    RecognitionOptions recognition;
    /// The hand model's settings; its `observe` is replaced by `observe` above, so that the model
    /// fits with what the observation was made with.
    perception::HandModelApproachOptions hand_model;
};

/// A line for the operator about what the composition found or did.
struct ObservationNote {
    enum class Kind {
        Info,        ///< what was found (the type, the object's pose)
        Correction,  ///< where the hand model replaced what the camera measured
        Warning,     ///< what the operator should act on (the hand too near, no marker, no type)
    };
    Kind kind = Kind::Info;
    std::string text;
};

/// Everything observed of one demonstration. observation.status says whether there is a result;
/// without one (no hand, never reached, never still) only `observation` is filled.
struct DemonstrationObservation {
    perception::Observation observation;
    /// The object's pose from its marker, or why there is none (no known marker seen; not looked for).
    Outcome<perception::ObjectPose> object_pose = Outcome<perception::ObjectPose>::none("not looked for");
    /// The pre-grasp type, or why there is none (no recogniser, too little skin in the ROI, no
    /// example of the approach group in the database).
    Outcome<PreGraspRecognition> recognition = Outcome<PreGraspRecognition>::none("no hand-pose database given");
    /// The recognised type's hand model fitted to the hand, whether its approach end was taken or not.
    std::optional<perception::HandModelApproach> hand_model;
    std::vector<ObservationNote> notes;  ///< in the order the steps ran

    bool ok() const { return observation.status == perception::ObservationStatus::Ok; }
    /// The notes of one kind or more, in order (teach's report takes the corrections and warnings).
    std::vector<std::string> notesOf(std::initializer_list<ObservationNote::Kind> kinds) const;
};

/// Observes `recording` (open it with rgbd::FrameCaching::Keep so that each frame is decoded once)
/// with `options`. Recognises the pre-grasp type only with a `recogniser` (built once from the
/// database; searches only read it, so threads may share it). `progress` sees the observer's
/// pass over the frames and may cancel it (the result is then what the frames so far gave). Throws
/// InputError for bad input (an unreadable frame, no table, an operator's approach end that does not
/// fit), naming the file and frame.
DemonstrationObservation observeDemonstration(const rgbd::RecordingReader& recording,
                                              const DemonstrationOptions& options,
                                              const handpose::Recogniser* recogniser,
                                              const rgbd::ProgressFn& progress = {});

/// observation.json (docs/formats.md): the observation, the object's pose, the recognition and the
/// hand model.
nlohmann::json observationFileJson(const DemonstrationObservation& demonstration);

/// What mapping takes from an observed demonstration, as mappingInputFromObservation reads it from
/// observation.json: the track, approach end and line frames, the candidates' box, the object's pose,
/// the table and the human type (`human_type_override` when > 0, else the recognised one). Throws
/// InputError naming `source` where there is no result, no type 1..9 or no contact candidate.
grasping::MappingInput mappingInputOf(const DemonstrationObservation& demonstration, const std::string& source,
                                      int human_type_override = 0);

}  // namespace grasp::pipeline
