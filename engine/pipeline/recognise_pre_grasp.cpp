#include "pipeline/recognise_pre_grasp.h"

#include "core/errors.h"
#include "core/json_fields.h"
#include "db/import_export.h"
#include "grasp/grasp_types.h"
#include "handpose/feature_set.h"
#include "rgbd/recording.h"

namespace grasp::pipeline {

std::optional<ObservedRoi> observedHandRoi(const rgbd::RecordingReader& reader, const perception::Observation& o,
                                           const RecognitionOptions& options) {
    if (o.track.empty() || o.approach_end_frame < 0) return std::nullopt;
    // The tracked frame nearest before (approach end - k): the pose is formed, the fingers still open.
    const int wanted = o.approach_end_frame - handpose::kRoiFramesBeforeApproachEnd;
    const perception::HandObservation* hand = nullptr;
    for (const auto& h : o.track)
        if (h.frame <= wanted || !hand) hand = &h;
    const rgbd::RgbdFrame frame = reader.readFrame(hand->frame);
    const cv::Mat skin = perception::skinMask(frame.color, options.skin);
    const auto roi = handpose::extractHandRoi(skin, hand->centroid_W, reader.info().intrinsics, reader.info().X_WC,
                                              options.roi);
    if (!roi) return std::nullopt;
    return ObservedRoi{hand->frame, roi->rect, roi->binary};
}

std::optional<std::int64_t> importRecordingRoi(db::Database& database, const rgbd::RecordingReader& reader,
                                               const perception::Observation& o, const std::string& label_in,
                                               const RecognitionOptions& options) {
    const std::filesystem::path& recording = reader.path();
    std::string label = label_in;
    if (label.empty()) {
        const std::filesystem::path truth = recording / "truth.json";
        if (!std::filesystem::exists(truth))
            throw InputError(recording.string() + ": no truth.json to label the hand from; give a label");
        const nlohmann::json doc = readJsonFile(truth);
        label = std::to_string(JsonReader(doc, truth.string()).integer("human_type"));
    }
    const auto roi = observedHandRoi(reader, o, options);
    if (!roi) return std::nullopt;
    db::NewSample sample;
    sample.label = label;
    sample.group = o.approach_group.empty() ? handpose::ApproachGroup::None
                                            : handpose::parseApproachGroup(o.approach_group);
    sample.source = db::SampleSource::fromRecording(std::filesystem::absolute(recording).string(), roi->frame,
                                                    roi->roi);
    sample.binary = roi->binary;
    return database.addSamples({sample}, db::defaultFeatureSets()).front();
}

Outcome<PreGraspRecognition> recognisePreGrasp(const rgbd::RecordingReader& recording,
                                               const perception::Observation& o, db::Database& database,
                                               const RecognitionOptions& options) {
    return recognisePreGrasp(recording, o, buildRecogniser(database, options), options);
}

handpose::Recogniser buildRecogniser(db::Database& database, const RecognitionOptions& options) {
    return handpose::Recogniser(options.recogniser, database.examples(options.recogniser.features));
}

Outcome<PreGraspRecognition> recognisePreGrasp(const rgbd::RecordingReader& recording,
                                               const perception::Observation& o, const handpose::Recogniser& recogniser,
                                               const RecognitionOptions& options) {
    using None = Outcome<PreGraspRecognition>;
    if (o.track.empty() || o.approach_end_frame < 0) return None::none("the hand was not tracked to an approach end");
    const auto roi = observedHandRoi(recording, o, options);
    if (!roi) return None::none("too little skin in the hand's ROI");
    PreGraspRecognition r;
    r.frame = roi->frame;
    r.roi = roi->roi;
    r.binary = roi->binary;
    r.hlac = handpose::FeatureSet{}.compute(roi->binary);
    const handpose::ApproachGroup group = o.approach_group.empty() ? handpose::ApproachGroup::None
                                                                   : handpose::parseApproachGroup(o.approach_group);
    const auto result = recogniser.recognise(options.recogniser.features.compute(r.binary), group);
    if (!result || result->neighbours.empty())
        return None::none("no example of approach group " + (o.approach_group.empty() ? "none" : o.approach_group) +
                          " in the database");
    r.label = result->label;
    r.neighbours = result->neighbours;
    r.neighbour_id = result->neighbours.front().id;
    r.distance = result->neighbours.front().distance;
    try {
        const int t = std::stoi(r.label);
        if (t >= 1 && t <= 9 && std::to_string(t) == r.label) {
            r.human_type = t;
            r.robot_type = grasping::robotType(t);
        }
    } catch (const std::exception&) {
        // A database of other labels: no grasp type.
    }
    return r;
}

void addRecognitionToJson(const PreGraspRecognition& r, nlohmann::json& j) {
    j["roi"] = {{"frame", r.frame}, {"x", r.roi.x}, {"y", r.roi.y}, {"w", r.roi.width}, {"h", r.roi.height}};
    j["hlac"] = r.hlac;
    nlohmann::json neighbours = nlohmann::json::array();
    for (const auto& n : r.neighbours)
        neighbours.push_back({{"id", n.id}, {"label", n.label}, {"distance", n.distance}});
    j["recognition"] = {{"human_type", r.human_type ? nlohmann::json(r.human_type) : nlohmann::json()},
                        {"robot_type", r.robot_type ? nlohmann::json(r.robot_type) : nlohmann::json()},
                        {"label", r.label},
                        {"neighbour_id", r.neighbour_id},
                        {"distance", r.distance},
                        {"neighbours", neighbours}};
}

}  // namespace grasp::pipeline
