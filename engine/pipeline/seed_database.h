// Seeding the hand-pose database with the virtual Kinect: for each human pre-grasp type, hands of
// varied size, skin tone and pose reach for an object the paper demonstrates that type on; the ROI
// of each (from the sensor's noisy colour image, the same skin rule and ROI rule observe uses) is
// stored with its type and approach group.
#pragma once

#include <cstdint>
#include <functional>
#include <map>

#include "db/database.h"
#include "db/import_export.h"
#include "handpose/hand_roi.h"
#include "perception/skin.h"

namespace grasp::pipeline {

struct SeedOptions {
    int per_type = 20;  ///< right-hand samples per human type 1..9
    /// Left-hand samples per type besides them (-1: half of per_type): an operator shows the grasp
    /// with whichever hand is nearer the object, and a left hand's silhouette is no right hand's.
    int left_per_type = -1;
    /// The left-hand samples per type these options ask for.
    int leftPerType() const { return left_per_type < 0 ? per_type / 2 : left_per_type; }
    std::uint64_t seed = 1000;  ///< first demonstration seed; sample i uses seed + i
    double variation = 1.0;     ///< the virtual Kinect's variation level
    bool noise = true;
    handpose::RoiOptions roi;
    perception::SkinRule skin;
};

struct SeedReport {
    int added = 0;
    int skipped = 0;              ///< renders whose ROI held too little skin
    std::map<int, int> per_type;  ///< human type -> samples added
};

/// Renders and stores the samples in one transaction. Needs a current GL context. `progress` gets
/// (done, total) and may return false to stop (then nothing is stored).
SeedReport seedDatabase(db::Database& database, const SeedOptions& options,
                        const std::function<bool(int, int)>& progress = {});

}  // namespace grasp::pipeline
