#include "pipeline/seed_database.h"

#include <random>
#include <string>
#include <vector>

#include "core/errors.h"
#include "grasp/grasp_types.h"
#include "synth/demonstration.h"

namespace grasp::pipeline {
namespace {

handpose::ApproachGroup toHandposeGroup(grasping::ApproachGroup g) {
    switch (g) {
        case grasping::ApproachGroup::X: return handpose::ApproachGroup::X;
        case grasping::ApproachGroup::Y: return handpose::ApproachGroup::Y;
        case grasping::ApproachGroup::Z: return handpose::ApproachGroup::Z;
    }
    return handpose::ApproachGroup::None;
}

}  // namespace

SeedReport seedDatabase(db::Database& database, const SeedOptions& o, const std::function<bool(int, int)>& progress) {
    if (o.per_type < 1 || o.per_type > 100000) throw InputError("--per-type must be within 1..100000");
    // The objects the paper demonstrates each type on.
    std::map<int, std::vector<std::string>> objects_for_type;
    for (const auto& [object, type] : synth::paperCases()) objects_for_type[type].push_back(object);

    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0), yaw(-20.0, 20.0);
    std::vector<db::NewSample> samples;
    SeedReport report;
    const int left_per_type = o.leftPerType();
    if (left_per_type > 100000) throw InputError("--left-per-type must be within 0..100000");
    const int total = 9 * (o.per_type + left_per_type);
    int done = 0;
    // The right hands first, then the left ones, so a database seeded without left hands holds the
    // same right-hand samples.
    for (int pass = 0; pass < 2; ++pass)
        for (int type = 1; type <= 9; ++type) {
            const auto& objects = objects_for_type[type];
            const bool left = pass == 1;
            for (int n = 0; n < (left ? left_per_type : o.per_type); ++n, ++done) {
                synth::DemoOptions demo;
                demo.object = objects[n % objects.size()];
                demo.human_type = type;
                demo.left_hand = left;
                demo.seed = o.seed + static_cast<std::uint64_t>(done);
                const synth::TableArea area = synth::demonstrationArea(type);
                const double x = area.x_min + (area.x_max - area.x_min) * unit(rng);
                const double y = area.y_min + (area.y_max - area.y_min) * unit(rng);
                demo.object_pose = {x, y, yaw(rng)};
                demo.frames = 60;
                demo.variation = o.variation;
                demo.noise = o.noise;
                synth::DemonstrationJob job(demo, {});
                const synth::HandView view = job.handView(handpose::kRoiFramesBeforeApproachEnd);
                const cv::Mat skin = perception::skinMask(view.color, o.skin);
                const auto roi = handpose::extractHandRoi(skin, view.hand_centroid_W, view.intrinsics, view.X_WC,
                                                          o.roi);
                if (!roi) {
                    ++report.skipped;
                } else {
                    db::NewSample sample;
                    sample.label = std::to_string(type);
                    sample.group = toHandposeGroup(grasping::approachGroup(type));
                    sample.source = db::SampleSource::fromRecording(
                        "virtual-kinect:" + demo.object + ":seed" + std::to_string(demo.seed) + (left ? ":left" : ""),
                        view.frame, roi->rect);
                    sample.binary = roi->binary;
                    samples.push_back(std::move(sample));
                    ++report.per_type[type];
                }
                if (progress && !progress(done + 1, total)) return {};
            }
        }
    database.addSamples(samples, db::defaultFeatureSets());
    report.added = static_cast<int>(samples.size());
    return report;
}

}  // namespace grasp::pipeline
