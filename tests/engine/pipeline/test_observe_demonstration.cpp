// The one composition of observe -> object pose -> recognise -> hand model (pipeline::
// observeDemonstration) against the CLI's observation.json of the same demo recording, and its
// typed mapping input against the one mapping reads from that file.
#include <gtest/gtest.h>

#include "core/errors.h"
#include "core/json_fields.h"
#include "db/database.h"
#include "grasp/mapping.h"
#include "pipeline/observe_demonstration.h"
#include "pipeline/seed_database.h"
#include "project/project.h"
#include "support/cli_runner.h"
#include "support/egl_fixture.h"
#include "support/temp_dir.h"
#include "synth/demonstration.h"

namespace fs = std::filesystem;
using namespace grasp;

namespace {

class ObserveDemonstration : public test::EglTest {};

// The demo project's box 7, as prepared, or rendered here from its generator when absent.
fs::path demoBox7(const fs::path& tmp) {
    const project::Project demo = project::Project::load(GRASP_SOURCE_DIR "/projects/demo");
    const project::RecordingEntry* entry = demo.find("box_7");
    if (!entry) throw std::runtime_error("projects/demo lists no box_7");
    if (fs::exists(entry->path / "recording.json")) return entry->path;
    const fs::path rec = tmp / "box_7";
    synth::generateDemonstration(synth::demoOptionsFromJson(entry->generator, "project.json", "box_7"), rec);
    return rec;
}

void expectSameVector(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const std::string& what) {
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-12) << what;
}

}  // namespace

TEST_F(ObserveDemonstration, MatchesTheCliObservationFileAndItsMappingInput) {
    test::TempDir tmp;
    const fs::path rec = demoBox7(tmp.path());
    {
        db::Database database = db::Database::create(tmp / "hands.sqlite");
        pipeline::SeedOptions seed;
        seed.per_type = 3;
        pipeline::seedDatabase(database, seed);
    }
    const fs::path file = tmp / "observation.json";
    const test::CliResult cli = test::runCli("observe " + rec.string() + " --db " + (tmp / "hands.sqlite").string() +
                                             " --out " + file.string());
    ASSERT_EQ(cli.exit_code, 0) << cli.output;

    db::Database database = db::Database::open(tmp / "hands.sqlite");
    const pipeline::DemonstrationOptions options;
    const handpose::Recogniser recogniser = pipeline::buildRecogniser(database, options.recognition);
    const rgbd::RecordingReader reader(rec, rgbd::FrameCaching::Keep);
    const pipeline::DemonstrationObservation d = pipeline::observeDemonstration(reader, options, &recogniser);
    ASSERT_TRUE(d.ok()) << d.observation.message;
    ASSERT_TRUE(d.recognition);
    ASSERT_TRUE(d.object_pose) << d.object_pose.reason();
    EXPECT_EQ(d.object_pose->object, "box");

    // The file the CLI wrote is the composition's result, field for field.
    const nlohmann::json written = readJsonFile(file);
    const nlohmann::json in_memory = pipeline::observationFileJson(d);
    EXPECT_EQ(written, in_memory) << "differs at: " << nlohmann::json::diff(written, in_memory).dump();
    // What the CLI printed are the composition's notes.
    for (const pipeline::ObservationNote& note : d.notes)
        EXPECT_NE(cli.output.find(note.text), std::string::npos) << note.text << "\n" << cli.output;

    // Mapping's input from the typed observation is the one mapping reads from the file.
    const grasping::MappingInput from_file = grasping::mappingInputFromObservation(written, file.string());
    const grasping::MappingInput typed = pipeline::mappingInputOf(d, file.string());
    ASSERT_EQ(typed.track_W.size(), from_file.track_W.size());
    for (size_t i = 0; i < typed.track_W.size(); ++i) {
        EXPECT_EQ(typed.track_W[i].frame, from_file.track_W[i].frame);
        expectSameVector(typed.track_W[i].p_W, from_file.track_W[i].p_W, "track point " + std::to_string(i));
    }
    EXPECT_EQ(typed.approach_end_frame, from_file.approach_end_frame);
    EXPECT_EQ(typed.line_frames, from_file.line_frames);
    EXPECT_EQ(typed.track_unreliable, from_file.track_unreliable);
    EXPECT_EQ(typed.human_type, from_file.human_type);
    expectSameVector(typed.candidates_W.min, from_file.candidates_W.min, "candidates' min");
    expectSameVector(typed.candidates_W.max, from_file.candidates_W.max, "candidates' max");
    ASSERT_TRUE(typed.X_WO && from_file.X_WO);
    EXPECT_LT((typed.X_WO->matrix() - from_file.X_WO->matrix()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(typed.object, from_file.object);
    ASSERT_TRUE(typed.table_plane_W && from_file.table_plane_W);
    EXPECT_LT((*typed.table_plane_W - *from_file.table_plane_W).cwiseAbs().maxCoeff(), 1e-12);

    // And the grasp mapped from either is the same.
    const grasping::MappingResult a = grasping::mapGrasp(typed), b = grasping::mapGrasp(from_file);
    ASSERT_TRUE(a && b) << a.reason() << " / " << b.reason();
    EXPECT_LT((a->X_WT.matrix() - b->X_WT.matrix()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_NEAR(a->width_m, b->width_m, 1e-12);
}

TEST_F(ObserveDemonstration, WithoutARecogniserHasNoTypeAndMappingSaysWhy) {
    test::TempDir tmp;
    const fs::path rec = demoBox7(tmp.path());
    const rgbd::RecordingReader reader(rec, rgbd::FrameCaching::Keep);
    const pipeline::DemonstrationObservation d = pipeline::observeDemonstration(reader, {}, nullptr);
    ASSERT_TRUE(d.ok()) << d.observation.message;
    EXPECT_FALSE(d.recognition);
    EXPECT_FALSE(d.hand_model);
    EXPECT_TRUE(pipeline::observationFileJson(d)["recognition"].is_null());
    try {
        pipeline::mappingInputOf(d, "box_7 (observation)");
        ADD_FAILURE() << "mapping took an observation with no type";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("box_7 (observation): no pre-grasp type"), std::string::npos) << e.what();
    }
    EXPECT_EQ(pipeline::mappingInputOf(d, "box_7", 7).human_type, 7);

    // Cancelled in the pass over the frames: nothing after the observer runs.
    const pipeline::DemonstrationObservation cancelled = pipeline::observeDemonstration(
        reader, {}, nullptr, [](int done, int) { return done < 10; });
    EXPECT_FALSE(cancelled.object_pose);
    EXPECT_TRUE(cancelled.notes.empty());
}
