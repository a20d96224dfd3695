// Seeding the database from the virtual Kinect: every type gets its samples with its approach group,
// and the recogniser tells the nine pre-grasp types apart on them.
#include <algorithm>

#include <gtest/gtest.h>

#include "db/database.h"
#include "handpose/recogniser.h"
#include "pipeline/seed_database.h"
#include "support/egl_fixture.h"
#include "support/temp_dir.h"

using namespace grasp;

class SeedDatabase : public test::EglTest {};

TEST_F(SeedDatabase, NineTypesWithTheirGroupsAndTellableApart) {
    test::TempDir tmp;
    db::Database database = db::Database::create(tmp / "hands.sqlite");
    pipeline::SeedOptions options;
    options.per_type = 6;  // and 3 left hands per type
    const pipeline::SeedReport report = pipeline::seedDatabase(database, options);
    EXPECT_EQ(report.added + report.skipped, 81);
    EXPECT_GE(report.added, 75);
    const auto samples = database.samples();
    ASSERT_EQ(static_cast<int>(samples.size()), report.added);
    const auto left = std::count_if(samples.begin(), samples.end(), [](const db::Sample& s) {
        return s.source.recording.find(":left") != std::string::npos;
    });
    EXPECT_LE(left, 27) << "the left hands say so in their source";
    EXPECT_GE(left, 27 - report.skipped);
    for (const auto& s : samples) {
        const int type = std::stoi(s.label);
        ASSERT_GE(type, 1);
        ASSERT_LE(type, 9);
        const handpose::ApproachGroup expected = type <= 3   ? handpose::ApproachGroup::X
                                                 : type <= 6 ? handpose::ApproachGroup::Y
                                                             : handpose::ApproachGroup::Z;
        EXPECT_EQ(s.group, expected) << "sample " << s.id;
    }
    // Leave-one-out with our best recogniser, within each approach group (the paper's reaches
    // about 0.87 with 10 per type; it needs more samples than this test renders).
    const auto options_best = handpose::RecogniserOptions::best();
    const auto examples = database.examples(options_best.features);
    int right = 0;
    for (size_t i = 0; i < examples.size(); ++i) {
        std::vector<handpose::Example> others = examples;
        others.erase(others.begin() + static_cast<long>(i));
        const handpose::Recogniser recogniser(options_best, others);
        const auto result = recogniser.recognise(examples[i].features, examples[i].group);
        right += result && result->label == examples[i].label;
    }
    EXPECT_GE(double(right) / examples.size(), 0.9) << right << " of " << examples.size();
}
