// The table's points against the exact table mask of rendered scenes (the virtual Kinect's noise,
// every object at several poses, the whole image: the table to its edges): the table that `segment`
// and observe's scene model find, against the plain 1 cm RANSAC band with a least-squares refit.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "perception/segmentation.h"
#include "rgbd/organized_cloud.h"
#include "support/egl_fixture.h"
#include "synth/demonstration.h"

namespace grasp::perception {
namespace {

// Intersection over union of the table's points with the true table, over pixels with a reading
// (the marker board, flat on the table, left out: real table scenes have none).
double tableIou(const SceneSegmentation& s, const synth::SceneView& view, const std::vector<Eigen::Vector3f>& points) {
    int both = 0, either = 0, missed = 0, extra = 0;
    for (size_t i = 0; i < points.size(); ++i) {
        if (!std::isfinite(points[i].z()) || view.marker_truth.data[i]) continue;
        const bool t = view.table_truth.data[i] != 0, p = s.labels[i] == kLabelTable;
        both += t && p;
        either += t || p;
        missed += t && !p, extra += p && !t;
    }
    std::printf("    %d table points, %d missed, %d taken for table\n", both + missed, missed, extra);
    return either ? double(both) / either : 1.0;
}

class TableSegmentation : public test::EglTest {};

TEST_F(TableSegmentation, FollowsTheSensorsNoiseAndTheTablesOutline) {
    struct Scene {
        const char* object;
        Eigen::Vector3d pose;
    };
    const Scene scenes[] = {{"box", {0.50, 0.00, 10.0}},    {"box", {0.36, -0.12, -30.0}},
                            {"bottle", {0.40, 0.10, 0.0}},  {"mug", {0.34, -0.05, 40.0}},
                            {"dish", {0.45, 0.05, 0.0}},    {"kettle", {0.52, -0.08, 20.0}},
                            {"dish", {0.33, -0.10, -20.0}}, {"mug", {0.55, 0.12, -60.0}}};
    double plain_sum = 0, grown_sum = 0, plain_worst = 1, grown_worst = 1;
    int n = 0;
    for (const Scene& sc : scenes) {
        synth::DemoOptions demo;
        demo.object = sc.object;
        demo.with_hand = false;
        demo.frames = 1;
        demo.seed = 4000 + n;
        demo.object_pose = sc.pose;
        synth::DemonstrationJob job(demo, {});
        const synth::SceneView view = job.sceneView(0);
        const rgbd::OrganizedCloud cloud = rgbd::depthToCloudW(view.depth_mm, view.intrinsics, 0.001, view.X_WC);
        SegmentOptions plain;
        plain.viewpoint = view.X_WC.translation();
        plain.plane.axis = Eigen::Vector3d::UnitZ();
        plain.table_band_k_sigma = 0.0;  // the 1 cm band of the refitted RANSAC plane, as PCL's
        SegmentOptions grown = plain;
        grown.table_band_k_sigma = SegmentOptions{}.table_band_k_sigma;
        grown.image_width = view.intrinsics.width;
        const double a = tableIou(segmentScene(cloud.points, plain, sc.object), view, cloud.points);
        const SceneSegmentation s = segmentScene(cloud.points, grown, sc.object);
        const double b = tableIou(s, view, cloud.points);
        std::printf("[ figure   ] %s at (%.2f, %.2f, %.0f deg): table IoU %.4f plain, %.4f grown\n", sc.object,
                    sc.pose.x(), sc.pose.y(), sc.pose.z(), a, b);
        EXPECT_FALSE(s.objects.empty()) << sc.object << ": the object still stands on the table";
        plain_sum += a, grown_sum += b, ++n;
        plain_worst = std::min(plain_worst, a), grown_worst = std::min(grown_worst, b);
    }
    std::printf("[ figure   ] table IoU over %d scenes: plain mean %.4f worst %.4f; grown mean %.4f worst %.4f\n", n,
                plain_sum / n, plain_worst, grown_sum / n, grown_worst);
    // Measured: plain mean 0.9940, worst 0.9743 (a dish's floor lies inside the 1 cm band); grown
    // mean 0.9999, worst 0.9996.
    EXPECT_GE(grown_sum / n, 0.998);
    EXPECT_GE(grown_worst, 0.995);
    EXPECT_GT(grown_sum / n, plain_sum / n);
    EXPECT_GT(grown_worst, plain_worst);
}

}  // namespace
}  // namespace grasp::perception
