// The recognised type's hand model where the camera cannot see the hand's nearest part: box 9,
// whose thumb closes on the box's far side under the back of the hand, against truth.json's
// approach end; the cases it must leave alone; and the depth it gives the fingers nearer than the
// sensor's range, against truth's centroids.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "perception/observer.h"
#include "perception/hand_model_approach.h"
#include "support/egl_fixture.h"
#include "support/temp_dir.h"
#include "synth/demonstration.h"

using namespace grasp;

namespace {

class HandModelApproach : public test::EglTest {};

struct Demo {
    const char* object;
    int type;
    std::uint64_t seed;
    Eigen::Vector3d pose;  // x, y, yaw (deg)
};

nlohmann::json renderDemo(const Demo& d, const std::filesystem::path& rec) {
    synth::DemoOptions o;
    o.object = d.object;
    o.human_type = d.type;
    o.seed = d.seed;
    o.object_pose = d.pose;
    o.frames = 90;
    return synth::generateDemonstration(o, rec);
}

}  // namespace

TEST_F(HandModelApproach, EndsBoxNinesApproachWhereTheHiddenThumbReachesTheBox) {
    // The demo's box 9 and two the model was never looked at on (box turned either way, off-centre).
    const Demo cases[] = {{"box", 9, 102, {0.52, 0.0, 0.0}},
                          {"box", 9, 97002, {0.508, -0.01, -9.0}},
                          {"box", 9, 97005, {0.532, 0.05, 9.0}}};
    for (const Demo& c : cases) {
        test::TempDir dir("hand_model");
        const nlohmann::json truth = renderDemo(c, dir / "rec");
        const int truth_end = truth["approach_end_frame"].get<int>();
        const std::string name = "box 9 seed " + std::to_string(c.seed);
        perception::Observation o = perception::observeRecording(dir / "rec");
        ASSERT_EQ(o.status, perception::ObservationStatus::Ok) << name << ": " << o.message;
        const int by_distance = o.approach_end_frame;

        const auto model = perception::fitHandModelApproach(rgbd::RecordingReader(dir / "rec"), o, 9);
        ASSERT_TRUE(model) << name;
        std::printf(
            "%s: distance rule %d, hand model %d (truth %d), scale %.3f (truth %.3f), turn %.1f deg, fit %.1f mm "
            "RMS over %d frames, nearest part %.0f mm behind what the camera sees\n",
            name.c_str(), by_distance, model->approach_end_frame, truth_end, model->scale,
            truth["hand"]["scale"].get<double>(), model->turn_rad * 180 / M_PI, model->fit_rms_m * 1000,
            model->fitted_frames, model->nearest_behind_m * 1000);
        EXPECT_LE(std::abs(model->approach_end_frame - truth_end), 2) << name;
        EXPECT_LE(model->fit_rms_m, 0.005) << name;
        EXPECT_NEAR(model->scale, truth["hand"]["scale"].get<double>(), 0.08) << name;
        // The thumb is far behind the back of the hand the camera sees (truth.json: 9-11 cm).
        EXPECT_GT(model->nearest_behind_m, 0.06) << name;
        ASSERT_TRUE(model->taken) << name;
        // One distance per tracked frame, falling to the threshold at the end it gives.
        ASSERT_EQ(model->distances_m.size(), o.track.size()) << name;
        const auto at_end = std::find_if(model->distances_m.begin(), model->distances_m.end(),
                                         [&](const auto& d) { return d.first == model->approach_end_frame; });
        ASSERT_NE(at_end, model->distances_m.end()) << name;
        EXPECT_LT(at_end->second, model->approachThreshold(o.contact_distance_m)) << name;

        // The operator's end stands.
        perception::Observation chosen = o;
        chosen.approach_end_by_operator = true;
        EXPECT_FALSE(perception::applyHandModelApproach(chosen, *model)) << name;
        EXPECT_EQ(chosen.approach_end_frame, by_distance) << name;

        ASSERT_TRUE(perception::applyHandModelApproach(o, *model)) << name;
        EXPECT_EQ(o.approach_end_frame, model->approach_end_frame) << name;
        EXPECT_TRUE(o.approach_end_by_hand_model) << name;
        // The approach line now ends there too (or, too short, runs on to the final stage as marked).
        ASSERT_FALSE(o.approach_line_frames.empty()) << name;
        if (!o.approach_track_unreliable) {
            EXPECT_LE(o.approach_line_frames.back(), o.approach_end_frame) << name;
        }
        EXPECT_EQ(o.approach_group, truth["approach_group"].get<std::string>()) << name;
        nlohmann::json j = perception::observationToJson(o);
        j["hand_model"] = perception::handModelApproachToJson(*model);
        EXPECT_EQ(j["approach_end_by"], "hand model") << name;
        EXPECT_EQ(j["hand_model"]["approach_end_frame"], model->approach_end_frame) << name;
        EXPECT_EQ(j["hand_model"]["model_object_distance_m"].size(), o.track.size()) << name;
    }
}

TEST_F(HandModelApproach, LeavesAnApproachTheCameraSeesToTheDistanceRule) {
    // The mug's fingers, from the side, are in sight: the measured distance is the better figure.
    test::TempDir dir("hand_model");
    const nlohmann::json truth = renderDemo({"mug", 4, 11, {0.36, 0.0, 0.0}}, dir / "rec");
    perception::Observation o = perception::observeRecording(dir / "rec");
    ASSERT_EQ(o.status, perception::ObservationStatus::Ok) << o.message;
    const int by_distance = o.approach_end_frame;
    EXPECT_LE(std::abs(by_distance - truth["approach_end_frame"].get<int>()), 2);
    const auto model = perception::refineApproachEndByHandModel(rgbd::RecordingReader(dir / "rec"), o, 4);
    ASSERT_TRUE(model);
    std::printf("mug 4: hand model %d (distance rule %d), nearest part %.0f mm behind what the camera sees\n",
                model->approach_end_frame, by_distance, model->nearest_behind_m * 1000);
    EXPECT_FALSE(model->taken);
    EXPECT_LE(model->nearest_behind_m, 0.06);
    EXPECT_TRUE(model->depth_frames.empty()) << "the mug's hand stays within the sensor's range";
    EXPECT_EQ(o.approach_end_frame, by_distance);
    EXPECT_FALSE(o.approach_end_by_hand_model);
    EXPECT_EQ(perception::observationToJson(o)["approach_end_by"], "distance");

    // No type (a label that is not one) is no model; a type outside 1..9 asked for by name is an error.
    EXPECT_FALSE(perception::refineApproachEndByHandModel(rgbd::RecordingReader(dir / "rec"), o, 0));
    EXPECT_THROW(perception::fitHandModelApproach(rgbd::RecordingReader(dir / "rec"), o, 10), InputError);
}

namespace {

// The track's RMS distance to truth's visible-skin centroids, over the frames given (all tracked
// ones when empty).
double trackRms(const perception::Observation& o, const nlohmann::json& truth, const std::vector<int>& frames = {}) {
    double sq = 0.0;
    int n = 0;
    for (const auto& c : truth["hand_centroids_W"]) {
        const int f = c[0].get<int>();
        if (!frames.empty() && std::find(frames.begin(), frames.end(), f) == frames.end()) continue;
        for (const auto& h : o.track)
            if (h.frame == f) {
                sq += (h.centroid_W - Eigen::Vector3d(c[1], c[2], c[3])).squaredNorm();
                ++n;
            }
    }
    return n ? std::sqrt(sq / n) : 0.0;
}

}  // namespace

TEST_F(HandModelApproach, GivesTheFingersNearerThanTheSensorsRangeTheModelsDepth) {
    // A bottle 1 whose raised fingers come to 0.40-0.50 m from the camera, inside the Kinect's
    // range: read only on its far side, the hand's centroid was 1-4 cm too far along the ray.
    test::TempDir dir("hand_model");
    const nlohmann::json truth = renderDemo({"bottle", 1, 95101, {0.3528, -0.0608, -13.3}}, dir / "rec");
    perception::Observation o = perception::observeRecording(dir / "rec");
    ASSERT_EQ(o.status, perception::ObservationStatus::Ok) << o.message;
    ASSERT_GE(o.near_range_frames.size(), 10u);
    auto model = perception::fitHandModelApproach(rgbd::RecordingReader(dir / "rec"), o, 1);
    ASSERT_TRUE(model);
    const perception::Observation measured = o;
    const int changed = perception::refineNearRangeTrack(rgbd::RecordingReader(dir / "rec"), o, *model);
    const double before = trackRms(measured, truth), after = trackRms(o, truth);
    const double before_near = trackRms(measured, truth, model->depth_frames),
                 after_near = trackRms(o, truth, model->depth_frames);
    std::printf(
        "bottle 1 seed 95101: %d frames from the model's depth; track RMS %.1f -> %.1f mm (those frames %.1f -> "
        "%.1f mm)\n",
        changed, before * 1000, after * 1000, before_near * 1000, after_near * 1000);
    ASSERT_EQ(changed, static_cast<int>(model->depth_frames.size()));
    EXPECT_GE(changed, 10);
    EXPECT_GT(before, 0.01) << "the measured track misses 1 cm here; if it no longer does, pick a nearer hand";
    EXPECT_LE(after, 0.006);
    EXPECT_LE(after_near, 0.5 * before_near);
    // Only the frames the operator is warned of.
    for (int f : model->depth_frames)
        EXPECT_TRUE(std::count(o.near_range_frames.begin(), o.near_range_frames.end(), f)) << "frame " << f;
    EXPECT_EQ(perception::handModelApproachToJson(*model)["depth_frames"].size(), model->depth_frames.size());
}

TEST_F(HandModelApproach, JoinsTheFingersWithoutAReadingToTheModelsDepth) {
    // A bottle 1 entering the view from below: its thumb is read, the other fingers' tips, raised
    // to 0.46 m, show no reading at all, each its own blob, and the mask dropped them: the centroid
    // came out 3-6 cm off for five frames and 1-1.4 cm for fifteen more. Joined to the skin nearer
    // than the range beside them, their rays meet the model's fingers too.
    test::TempDir dir("hand_model");
    const nlohmann::json truth = renderDemo({"bottle", 1, 95104, {0.3297, 0.0688, 11.4}}, dir / "rec");
    perception::Observation o = perception::observeRecording(dir / "rec");
    ASSERT_EQ(o.status, perception::ObservationStatus::Ok) << o.message;
    auto model = perception::fitHandModelApproach(rgbd::RecordingReader(dir / "rec"), o, 1);
    ASSERT_TRUE(model);
    perception::Observation dropped = o;
    perception::HandModelApproachOptions dropping;
    dropping.near_range_join_px = 0;
    perception::HandModelApproach model_dropping = *model;
    perception::refineNearRangeTrack(rgbd::RecordingReader(dir / "rec"), dropped, model_dropping, dropping);
    const int changed = perception::refineNearRangeTrack(rgbd::RecordingReader(dir / "rec"), o, *model);
    const double before = trackRms(dropped, truth), after = trackRms(o, truth);
    std::printf(
        "bottle 1 seed 95104: %d frames from the model's depth; track RMS %.1f mm with the fingers dropped, "
        "%.1f mm joined\n",
        changed, before * 1000, after * 1000);
    EXPECT_GE(changed, 10);
    EXPECT_GT(before, 0.012) << "the fingers are no longer needed here; pick another case";
    EXPECT_LE(after, 0.01);
}
