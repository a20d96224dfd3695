// The pre-grasp type through observe: a database seeded by the virtual Kinect recognises
// demonstrations rendered with other seeds and object poses.
#include <cstdio>
#include <cstdlib>

#include <gtest/gtest.h>

#include "db/database.h"
#include "perception/observer.h"
#include "pipeline/recognise_pre_grasp.h"
#include "pipeline/seed_database.h"
#include "support/egl_fixture.h"
#include "support/temp_dir.h"
#include "synth/demonstration.h"

using namespace grasp;

class RecognisePreGrasp : public test::EglTest {};

TEST_F(RecognisePreGrasp, SeededDatabaseRecognisesOtherDemonstrations) {
    test::TempDir tmp;
    db::Database database = db::Database::create(tmp / "hands.sqlite");
    pipeline::SeedOptions seed;
    seed.per_type = 8;
    seed.seed = 7000;
    pipeline::seedDatabase(database, seed);

    // One demonstration of each of the nine types, at poses and seeds the database has not seen,
    // inside the area where the operator shows that type (synth::demonstrationArea). The figure on
    // a larger set, the kettle's included, is tools/recognition_figures.py's.
    const std::tuple<const char*, int, double, double, double> cases[] = {
        {"bottle", 1, 0.3, 0.4, 12.0}, {"dish", 2, 0.7, 0.6, -8.0},  {"dish", 3, 0.5, 0.2, 15.0},
        {"mug", 4, 0.6, 0.7, 10.0},    {"dish", 5, 0.2, 0.5, -14.0}, {"dish", 6, 0.8, 0.3, 5.0},
        {"box", 7, 0.4, 0.6, 18.0},    {"box", 8, 0.7, 0.3, -12.0},  {"box", 9, 0.3, 0.8, 8.0}};
    int right = 0;
    for (const auto& [object, type, fx, fy, yaw] : cases) {
        const synth::TableArea area = synth::demonstrationArea(type);
        synth::DemoOptions demo;
        demo.object = object;
        demo.human_type = type;
        demo.seed = 424242 + type;
        demo.object_pose = {area.x_min + fx * (area.x_max - area.x_min), area.y_min + fy * (area.y_max - area.y_min),
                            yaw};
        const auto rec = tmp / (std::string(object) + std::to_string(type));
        synth::generateDemonstration(demo, rec);
        const perception::Observation o = perception::observeRecording(rec);
        ASSERT_EQ(o.status, perception::ObservationStatus::Ok) << object << " " << type << ": " << o.message;
        const auto r = pipeline::recognisePreGrasp(rgbd::RecordingReader(rec), o, database);
        ASSERT_TRUE(r) << object << " " << type << ": no recognition";
        std::printf("%s type %d: recognised %d (group %s)\n", object, type, r->human_type, o.approach_group.c_str());
        EXPECT_EQ(r->binary.rows, 64);
        EXPECT_EQ(r->hlac.size(), 25u);
        EXPECT_LE(r->frame, o.approach_end_frame);
        EXPECT_EQ(r->human_type, type) << object;
        right += r->human_type == type;
        // The recognised type is within the observed approach group, as the paper restricts it.
        if (r->human_type) {
            EXPECT_EQ((r->human_type - 1) / 3, (type - 1) / 3) << object << " " << type;
        }
        nlohmann::json j = perception::observationToJson(o);
        pipeline::addRecognitionToJson(*r, j);
        EXPECT_EQ(j["recognition"]["human_type"].get<int>(), r->human_type);
        EXPECT_EQ(j["roi"]["frame"].get<int>(), r->frame);
    }
    std::printf("%d of 9 types recognised through observe\n", right);
}

TEST_F(RecognisePreGrasp, ImportRecordingAddsTheObservedHandWithItsTruthLabel) {
    test::TempDir tmp;
    synth::DemoOptions demo;
    demo.object = "bottle";
    demo.human_type = 4;
    demo.seed = 77;
    synth::generateDemonstration(demo, tmp / "bottle_4");
    synth::DemoOptions scene = demo;
    scene.with_hand = false;
    scene.frames = 5;
    synth::generateDemonstration(scene, tmp / "no_hand");
    const std::string db_file = (tmp / "hands.sqlite").string();
    db::Database::create(db_file);
    const auto run = [&](const std::string& args) {
        const std::string cmd = std::string(GRASP_STUDIO_EXE) + " db import " + db_file + " " + args +
                                " > /dev/null 2>&1";
        return WEXITSTATUS(std::system(cmd.c_str()));
    };
    EXPECT_EQ(run("--recording " + (tmp / "bottle_4").string()), 0);
    EXPECT_EQ(run("--recording " + (tmp / "bottle_4").string() + " --label 5"), 0);
    EXPECT_EQ(run("--recording " + (tmp / "no_hand").string()), 3) << "no hand seen is a result, not an error";
    EXPECT_EQ(run(""), 2) << "neither --csv nor --recording";
    db::Database database = db::Database::open(db_file);
    const auto samples = database.samples();
    ASSERT_EQ(samples.size(), 2u);
    EXPECT_EQ(samples[0].label, "4");
    EXPECT_EQ(samples[1].label, "5");
    EXPECT_EQ(samples[0].group, handpose::ApproachGroup::Y);
    EXPECT_EQ(samples[0].source.kind, db::SampleSource::Kind::Recording);
    EXPECT_GT(samples[0].source.frame, 0);
}
