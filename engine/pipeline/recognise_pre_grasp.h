// The pre-grasp hand pose of an observed demonstration (paper III.C): the hand's ROI a few frames
// before the approach ends, its HLAC features, and its nearest neighbours in the hand-pose database
// within the observed approach group.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/outcome.h"
#include "db/database.h"
#include "handpose/hand_roi.h"
#include "handpose/recogniser.h"
#include "perception/observer.h"
#include "perception/skin.h"
#include "rgbd/recording.h"

namespace grasp::pipeline {

struct RecognitionOptions {
    handpose::RecogniserOptions recogniser = handpose::RecogniserOptions::best();
    handpose::RoiOptions roi;
    perception::SkinRule skin;
};

struct PreGraspRecognition {
    int frame = -1;
    cv::Rect roi;             ///< in the colour image, pixels
    cv::Mat binary;           ///< the normalised hand image
    std::vector<float> hlac;  ///< HLAC-25, r = 1, valid border: the paper's query vector
    std::string label;        ///< the nearest neighbours' label
    int human_type = 0;       ///< the label as a type 1..9, 0 when the label is not one
    int robot_type = 0;
    std::int64_t neighbour_id = -1;
    double distance = 0.0;
    std::vector<handpose::Neighbour> neighbours;
};

/// The hand image of an observation: the ROI of the tracked frame a few frames before the approach
/// ends, normalised. Nothing when the ROI holds too little skin. Throws InputError for an unreadable frame.
struct ObservedRoi {
    int frame = -1;
    cv::Rect roi;
    cv::Mat binary;
};
std::optional<ObservedRoi> observedHandRoi(const rgbd::RecordingReader& recording,
                                           const perception::Observation& observation,
                                           const RecognitionOptions& options = {});

/// Adds the hand image of an observed recording to the database, labelled `label` or, when empty,
/// with the human type of the recording's truth.json. Returns the new sample's id, or nothing when
/// the observation saw no usable hand image. Throws InputError when no label can be found.
std::optional<std::int64_t> importRecordingRoi(db::Database& database, const rgbd::RecordingReader& recording,
                                               const perception::Observation& observation, const std::string& label,
                                               const RecognitionOptions& options = {});

/// Recognises the pre-grasp pose of `observation` (of `recording`). No recognition, with the
/// reason, when the hand was not tracked, its ROI holds too little skin or the database has no
/// example in the approach group. Throws InputError for an unreadable frame.
Outcome<PreGraspRecognition> recognisePreGrasp(const rgbd::RecordingReader& recording,
                                               const perception::Observation& observation, db::Database& database,
                                               const RecognitionOptions& options = {});

/// The same with a recogniser already built from the database (for many observations).
Outcome<PreGraspRecognition> recognisePreGrasp(const rgbd::RecordingReader& recording,
                                               const perception::Observation& observation,
                                               const handpose::Recogniser& recogniser,
                                               const RecognitionOptions& options = {});

/// The recogniser of `options` over the database's active samples (their features computed first
/// where missing): built once, it serves every observation of a run.
handpose::Recogniser buildRecogniser(db::Database& database, const RecognitionOptions& options = {});

/// Fills observation.json's roi, hlac and recognition fields.
void addRecognitionToJson(const PreGraspRecognition& r, nlohmann::json& observation_json);

}  // namespace grasp::pipeline
