// Observation on synthetic demonstrations rendered by the virtual Kinect (EGL), against their
// truth.json: the approach end within +-2 frames, the hand track within 1 cm RMS, the contact
// candidates' box containing the true contact points within 1 cm; and the "no result" cases.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/errors.h"
#include "core/json_fields.h"
#include "perception/observer.h"
#include "rgbd/recording.h"
#include "support/egl_fixture.h"
#include "support/temp_dir.h"
#include "synth/demonstration.h"

namespace fs = std::filesystem;
using namespace grasp;
using namespace grasp::perception;

namespace {

class ObserveSynthetic : public test::EglTest {};

struct Figures {
    int approach_error = 0;
    double track_rms_m = 0;
    double contact_outside_m = 0;  // how far the worst true contact point lies outside the box
    int matched = 0;
};

// A demonstration of `type` on `object` at `pose` (x, y, yaw in degrees); its truth.
nlohmann::json renderDemo(const std::string& object, int type, std::uint64_t seed, const Eigen::Vector3d& pose,
                          const fs::path& rec, int frames = 90) {
    synth::DemoOptions d;
    d.object = object;
    d.human_type = type;
    d.seed = seed;
    d.object_pose = pose;
    d.frames = frames;
    return synth::generateDemonstration(d, rec);
}

double outside(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return (lo - p).cwiseMax(p - hi).cwiseMax(0.0).norm();
}

Figures compare(const Observation& o, const nlohmann::json& truth) {
    Figures f;
    f.approach_error = o.approach_end_frame - truth.at("approach_end_frame").get<int>();
    std::map<int, Eigen::Vector3d> centroids;
    for (const auto& c : truth.at("hand_centroids_W"))
        centroids[c[0].get<int>()] = {c[1].get<double>(), c[2].get<double>(), c[3].get<double>()};
    double sum = 0;
    for (const auto& h : o.track) {
        const auto it = centroids.find(h.frame);
        if (it == centroids.end()) continue;
        sum += (h.centroid_W - it->second).squaredNorm();
        ++f.matched;
    }
    f.track_rms_m = f.matched ? std::sqrt(sum / f.matched) : 1e9;
    for (const auto& c : truth.at("contact_points_W")) {
        const Eigen::Vector3d p(c[0].get<double>(), c[1].get<double>(), c[2].get<double>());
        f.contact_outside_m = std::max(f.contact_outside_m, outside(p, o.contact_min_W, o.contact_max_W));
    }
    return f;
}

}  // namespace

TEST_F(ObserveSynthetic, DemonstrationsAgreeWithTheirTruth) {
    struct Case {
        const char* object;
        int type;
        std::uint64_t seed;
        Eigen::Vector3d pose;
        int frames;
    };
    // A fixed set where today's observer meets the figures, one of each approach group and
    // more (box 8 is the demo's, from above; the demo's kettle is in
    // PlacesTheSkinNearerThanTheRangeByTheHandsDepthProfile). Known gaps (docs/observation.md): where
    // the hand's nearest point lies far behind what the camera sees (box 9's thumb under the hand,
    // the kettle's fingers under the back of the hand, 5-11 cm; truth.json's closest_hand_point_W)
    // the distance rule's approach end can come 3-23 frames off (box 9's is the recognised type's
    // hand model's, test_hand_model_approach.cpp); where bottle 1's raised fingers come nearer than
    // the Kinect's 0.5 m, its track is 1-4 cm off (the hand model's depth, ibid.). bottle 4 (seed
    // 108, the demo's) needs the depth of the fingers the Kinect loses.
    const Case cases[] = {
        {"mug", 4, 11, {0.36, 0.0, 0.0}, 75},
        {"dish", 2, 12, {0.40, 0.06, 25.0}, 75},
        {"dish", 5, 14, {0.38, 0.03, -20.0}, 75},
        {"bottle", 4, 108, {0.36, 0.0, 0.0}, 90},
        {"box", 8, 101, {0.52, 0.0, 0.0}, 90},
        // The demo's dish 6: a dark hand whose shaded fingertips at the rim fall under the skin
        // rule's chroma (it ended 3 frames late before they joined the hand).
        {"dish", 6, 106, {0.31, 0.0, 0.0}, 90},
    };
    for (const Case& c : cases) {
        test::TempDir dir("observe");
        const nlohmann::json truth = renderDemo(c.object, c.type, c.seed, c.pose, dir.path() / "rec", c.frames);
        const Observation o = observeRecording(dir.path() / "rec");
        const std::string name = std::string(c.object) + " type " + std::to_string(c.type) + " seed " +
                                 std::to_string(c.seed);
        ASSERT_EQ(o.status, ObservationStatus::Ok) << name << ": " << o.message;
        const Figures f = compare(o, truth);
        std::printf(
            "%s: approach end %d (truth %d), track RMS %.4f m over %d frames, contacts outside box by %.4f m, "
            "%d candidates\n",
            name.c_str(), o.approach_end_frame, truth["approach_end_frame"].get<int>(), f.track_rms_m, f.matched,
            f.contact_outside_m, o.contact_count);
        EXPECT_LE(std::abs(f.approach_error), 2) << name;
        EXPECT_LE(f.track_rms_m, 0.01) << name;
        EXPECT_GE(f.matched, static_cast<int>(truth["hand_centroids_W"].size()) * 8 / 10) << name;
        EXPECT_LE(f.contact_outside_m, 0.01) << name;
        EXPECT_EQ(o.approach_group, truth["approach_group"].get<std::string>()) << name;
        EXPECT_LT(o.reference_frame, truth["object_only_frames"].get<int>()) << name;
        // A frame is reliable with at least half the resting hand's share of own readings, and the
        // approach ends on one.
        std::vector<double> resting_read;
        for (const auto& h : o.track)
            if (h.frame >= o.final_begin && h.frame <= o.final_end) resting_read.push_back(h.read_fraction);
        ASSERT_FALSE(resting_read.empty()) << name;
        std::nth_element(resting_read.begin(), resting_read.begin() + resting_read.size() / 2, resting_read.end());
        EXPECT_NEAR(o.min_reliable_read_fraction, 0.5 * resting_read[resting_read.size() / 2], 1e-12) << name;
        const auto end = std::find_if(o.track.begin(), o.track.end(),
                                      [&](const HandObservation& h) { return h.frame == o.approach_end_frame; });
        ASSERT_NE(end, o.track.end()) << name;
        EXPECT_GE(end->read_fraction, o.min_reliable_read_fraction) << name;
        // observation.json carries the interfaces.md fields.
        const nlohmann::json j = observationToJson(o);
        for (const char* key : {"recording", "reference_frame", "approach_end_frame", "hand_track_W", "approach_group",
                                "roi", "hlac", "recognition", "contact_candidates", "X_WO", "format", "version"})
            EXPECT_TRUE(j.contains(key)) << key;
    }
}

TEST_F(ObserveSynthetic, NoHandAndNeverReachedAreResultsNotErrors) {
    test::TempDir dir("observe");
    synth::DemoOptions d;
    d.with_hand = false;
    d.frames = 12;
    synth::generateDemonstration(d, dir.path() / "empty");
    const Observation none = observeRecording(dir.path() / "empty");
    EXPECT_EQ(none.status, ObservationStatus::NoHandSeen);
    EXPECT_NE(none.message.find("no hand seen"), std::string::npos) << none.message;

    // A demonstration cut off well before the hand arrives.
    d.with_hand = true;
    d.frames = 60;
    const nlohmann::json truth = synth::generateDemonstration(d, dir.path() / "full");
    const int keep = truth["approach_end_frame"].get<int>() - 10;
    {
        const rgbd::RecordingReader full(dir.path() / "full");
        rgbd::RecordingWriter w(dir.path() / "cut", full.info());
        for (int i = 0; i < keep; ++i) w.writeFrame(full.readFrame(i));
        w.commit();
    }
    const Observation cut = observeRecording(dir.path() / "cut");
    EXPECT_EQ(cut.status, ObservationStatus::NeverReached) << cut.message;
    EXPECT_NE(cut.message.find("never reached"), std::string::npos) << cut.message;
    EXPECT_FALSE(cut.track.empty());

    // The CLI: exit 3 with the line on stderr.
    const std::string cmd = std::string(GRASP_STUDIO_EXE) + " observe " + (dir.path() / "cut").string() + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::string out;
    char buf[512];
    while (fgets(buf, sizeof buf, p)) out += buf;
    const int rc = pclose(p);
    EXPECT_EQ(WEXITSTATUS(rc), 3) << out;
    EXPECT_NE(out.find("hand never reached the object"), std::string::npos) << out;

    // A reference frame that does not exist is bad input, named.
    ObserveOptions o;
    o.reference_frame = 500;
    try {
        observeRecording(dir.path() / "cut", o);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("reference frame 500"), std::string::npos) << e.what();
    }
}

TEST_F(ObserveSynthetic, AHandFromTheFirstFrameLeavesNoReferenceFrame) {
    test::TempDir dir("observe");
    synth::DemoOptions d;
    d.object_only_frames = 0;
    d.frames = 30;
    synth::generateDemonstration(d, dir.path() / "rec");
    ObserveOptions o;
    o.scene.search_frames = 8;
    try {
        observeRecording(dir.path() / "rec", o);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no reference frame"), std::string::npos) << e.what();
    }
}

// The operator is told when the hand came nearer than the Kinect's 0.5 m minimum range, where its
// depth is a guess: the demo's bottle 1, whose raised fingers come within 0.41-0.48 m of the camera,
// and not the mug, whose hand stays beyond 0.59 m. Truth is the camera depth of truth.json's centroid
// of the visible skin: where that is nearer than the range, most of the hand is.
TEST_F(ObserveSynthetic, WarnsWhenTheHandComesNearerThanTheSensorsRange) {
    struct Case {
        const char* object;
        int type;
        std::uint64_t seed;
        bool near;
    };
    for (const Case& c : {Case{"bottle", 1, 107, true}, Case{"mug", 4, 11, false}}) {
        test::TempDir dir("observe");
        synth::DemoOptions d;
        d.object = c.object;
        d.human_type = c.type;
        d.seed = c.seed;
        d.object_pose = {0.36, 0.0, 0.0};
        const nlohmann::json truth = synth::generateDemonstration(d, dir.path() / "rec");
        const Eigen::Isometry3d X_CW = rgbd::readRecordingInfo(dir.path() / "rec").X_WC.inverse();
        const Observation o = observeRecording(dir.path() / "rec");
        ASSERT_EQ(o.status, ObservationStatus::Ok) << c.object << ": " << o.message;
        std::vector<int> truly_near;
        double nearest_m = 1e9;
        for (const auto& t : truth.at("hand_centroids_W")) {
            const double z = (X_CW * Eigen::Vector3d(t[1].get<double>(), t[2].get<double>(), t[3].get<double>())).z();
            nearest_m = std::min(nearest_m, z);
            const int frame = t[0].get<int>();
            const bool tracked = std::any_of(o.track.begin(), o.track.end(),
                                             [&](const auto& h) { return h.frame == frame; });
            if (z < 0.49 && tracked) truly_near.push_back(frame);
        }
        const nlohmann::json j = observationToJson(o);
        ASSERT_TRUE(j.contains("warnings")) << c.object;
        if (!c.near) {
            ASSERT_GT(nearest_m, 0.55) << "the mug's hand is meant to stay beyond the sensor's range";
            EXPECT_TRUE(o.near_range_frames.empty()) << c.object;
            EXPECT_TRUE(o.near_range_warning.empty()) << o.near_range_warning;
            EXPECT_TRUE(j["warnings"].empty());
            continue;
        }
        ASSERT_GE(truly_near.size(), 4u) << "bottle 1's hand is meant to come nearer than the sensor's range";
        for (int frame : truly_near)
            EXPECT_TRUE(std::count(o.near_range_frames.begin(), o.near_range_frames.end(), frame)) << "frame " << frame;
        ASSERT_FALSE(o.near_range_frames.empty());
        const std::string span = std::to_string(o.near_range_frames.front()) + "-" +
                                 std::to_string(o.near_range_frames.back());
        EXPECT_NE(o.near_range_warning.find(span), std::string::npos) << o.near_range_warning;
        EXPECT_NE(o.near_range_warning.find("further from the camera"), std::string::npos) << o.near_range_warning;
        ASSERT_EQ(j["warnings"].size(), 1u);
        EXPECT_EQ(j["warnings"][0], o.near_range_warning);
        EXPECT_EQ(j["hand_near_range_frames"].size(), o.near_range_frames.size());
    }
}

// The demo's kettle: its wrist enters the view at 0.44 m, inside the Kinect's 0.5 m range, and is
// read only on its far side. Put just inside the range, the entering hand's centroid came out 3-5 cm
// too deep and the track missed 1 cm; placed by the depth profile of the hand where it was read
// best, the track meets the figures, and so do the approach end and the contacts.
TEST_F(ObserveSynthetic, PlacesTheSkinNearerThanTheRangeByTheHandsDepthProfile) {
    test::TempDir dir("observe");
    const nlohmann::json truth = renderDemo("kettle", 7, 109, {0.52, 0.0, 0.0}, dir.path() / "rec");
    ObserveOptions guessed_options;
    guessed_options.near_range_profile_min_read = 2.0;  // no frame qualifies: the skin stays just inside the range
    const Observation guessed = observeRecording(dir.path() / "rec", guessed_options);
    const Observation o = observeRecording(dir.path() / "rec");
    ASSERT_EQ(o.status, ObservationStatus::Ok) << o.message;
    ASSERT_EQ(guessed.status, ObservationStatus::Ok) << guessed.message;
    const Figures before = compare(guessed, truth), after = compare(o, truth);
    std::printf(
        "kettle 7 seed 109: track RMS %.1f -> %.1f mm, approach end %+d -> %+d frames, contacts outside the box "
        "by %.1f -> %.1f mm; profile of frame %d\n",
        before.track_rms_m * 1000, after.track_rms_m * 1000, before.approach_error, after.approach_error,
        before.contact_outside_m * 1000, after.contact_outside_m * 1000, o.near_range_profile_frame);
    EXPECT_GT(before.track_rms_m, 0.01) << "the guessed track meets 1 cm here; if so, pick a nearer hand";
    EXPECT_EQ(guessed.near_range_profile_frame, -1);
    EXPECT_LE(after.track_rms_m, 0.005);
    EXPECT_LE(std::abs(after.approach_error), 2);
    EXPECT_LE(after.contact_outside_m, 0.01);
    // Only warned frames take a profile's depth, always nearer than just inside the range, and the
    // profile is of a frame the operator is not warned of.
    ASSERT_GE(o.near_range_frames.size(), 10u);
    EXPECT_FALSE(std::count(o.near_range_frames.begin(), o.near_range_frames.end(), o.near_range_profile_frame));
    int placed = 0;
    for (const auto& h : o.track) {
        if (h.near_range_depth_m <= 0) continue;
        ++placed;
        EXPECT_TRUE(std::count(o.near_range_frames.begin(), o.near_range_frames.end(), h.frame)) << "frame " << h.frame;
        EXPECT_LT(h.near_range_depth_m, 0.49) << "frame " << h.frame;
    }
    EXPECT_GE(placed, 10);
    const nlohmann::json j = observationToJson(o);
    EXPECT_EQ(j["hand_near_range_depth_m"].size(), static_cast<size_t>(placed));
    EXPECT_EQ(j["near_range_profile_frame"], o.near_range_profile_frame);
    EXPECT_NE(o.near_range_warning.find("depth profile in frame " + std::to_string(o.near_range_profile_frame)),
              std::string::npos)
        << o.near_range_warning;
}

// A dish's floor stands 9 mm above the table, inside the 10 mm band of the table's fit and under the
// 12 mm from which the segmentation takes objects. Dish 6 seed 95604's thumb rests on it: without the
// object's low surface no reference point was there to hide, and its true contacts lay 1.2 cm outside
// the box. The low surface is the dish and nothing else: every point of it lies on the floor (6.6 cm
// radius, 9 mm up) or the foot of the wall rising from it, none on the table around the dish
// (outside 11 cm, at 0), and the hand's distance (and so the approach end) does not see it.
TEST_F(ObserveSynthetic, TakesADishsFloorForContactsAsTheObjectsLowSurface) {
    test::TempDir dir("observe");
    const nlohmann::json truth = renderDemo("dish", 6, 95604, {0.3795, 0.0681, -17.1}, dir.path() / "rec");
    ObserveOptions standing_only;
    standing_only.scene.low_surface_k_sigma = 0;
    const Observation before = observeRecording(dir.path() / "rec", standing_only);
    const Observation o = observeRecording(dir.path() / "rec");
    ASSERT_EQ(o.status, ObservationStatus::Ok) << o.message;
    ASSERT_EQ(before.status, ObservationStatus::Ok) << before.message;
    const Figures without = compare(before, truth), with = compare(o, truth);
    std::printf("dish 6 seed 95604: contacts outside the box by %.1f -> %.1f mm (%d -> %d candidates)\n",
                without.contact_outside_m * 1000, with.contact_outside_m * 1000, before.contact_count, o.contact_count);
    EXPECT_GT(without.contact_outside_m, 0.01) << "the floor is not needed here any more; pick another case";
    EXPECT_LE(with.contact_outside_m, 0.01);
    EXPECT_EQ(o.approach_end_frame, before.approach_end_frame);
    EXPECT_EQ(o.track.size(), before.track.size());

    const rgbd::RecordingReader reader(dir.path() / "rec");
    const SceneModel scene = buildSceneModel(reader, o.reference_frame, ObserveOptions().scene);
    ASSERT_GT(scene.object_low_pixels.size(), 500u);
    ASSERT_EQ(scene.object_low_pixels.size(), scene.object_low_points_W.size());
    const Eigen::Isometry3d X_OW = JsonReader(truth, "truth.json").pose("X_WO").inverse();
    for (const auto& p : scene.object_low_points_W) {
        const Eigen::Vector3d p_O = X_OW * p.cast<double>();
        // The wall: r 6.6 -> 10.6 cm from 9 to 25 mm up, so by 17 mm up it is 8.6 cm out.
        EXPECT_LT(p_O.head<2>().norm(), 0.086) << p_O.transpose();
        EXPECT_GT(p_O.z(), 0.005) << p_O.transpose();
        EXPECT_LT(p_O.z(), 0.017) << p_O.transpose();
    }
}

// The operator's approach end replaces the distance rule's: the approach line stops there and
// observation.json says whose end it is. A frame without the hand, or one after the final grasp stage
// has begun, is bad input, named.
TEST_F(ObserveSynthetic, TheOperatorCanNameTheApproachEnd) {
    test::TempDir dir("observe");
    synth::DemoOptions d;
    d.frames = 60;
    synth::generateDemonstration(d, dir.path() / "rec");
    const Observation automatic = observeRecording(dir.path() / "rec");
    ASSERT_EQ(automatic.status, ObservationStatus::Ok) << automatic.message;
    EXPECT_FALSE(automatic.approach_end_by_operator);
    EXPECT_EQ(observationToJson(automatic)["approach_end_by"], "distance");

    ObserveOptions options;
    const int chosen = automatic.approach_end_frame - 5;
    options.approach_end_frame = chosen;
    const Observation named = observeRecording(dir.path() / "rec", options);
    ASSERT_EQ(named.status, ObservationStatus::Ok) << named.message;
    EXPECT_EQ(named.approach_end_frame, chosen);
    EXPECT_TRUE(named.approach_end_by_operator);
    ASSERT_FALSE(named.approach_line_frames.empty());
    EXPECT_LE(named.approach_line_frames.back(), chosen);
    EXPECT_LT(named.approach_line_frames.size(), automatic.approach_line_frames.size());
    EXPECT_EQ(named.final_begin, automatic.final_begin);  // the final stage does not depend on it
    EXPECT_EQ(observationToJson(named)["approach_end_by"], "operator");

    auto refused = [&](int frame, const std::string& why) {
        ObserveOptions bad;
        bad.approach_end_frame = frame;
        try {
            observeRecording(dir.path() / "rec", bad);
            ADD_FAILURE() << "frame " << frame << " was taken";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("frame " + std::to_string(frame) + ", " + why), std::string::npos)
                << e.what();
        }
    };
    refused(0, "shows no hand");
    refused(automatic.final_begin + 1, "is after the final grasp stage begins");

    // The CLI's --approach-end.
    const fs::path out = dir.path() / "named.json";
    const std::string cmd = std::string(GRASP_STUDIO_EXE) + " observe " + (dir.path() / "rec").string() +
                            " --approach-end " + std::to_string(chosen) + " --out " + out.string() +
                            " > /dev/null 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    const nlohmann::json j = readJsonFile(out);
    EXPECT_EQ(j["approach_end_frame"], chosen);
    EXPECT_EQ(j["approach_end_by"], "operator");
}
