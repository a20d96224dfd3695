// Per-frame observation (engine/perception's FrameObserver) against the straightforward PCL pipeline
// a lab would write (PassThrough, SACSegmentation every frame, OctreePointCloudChangeDetector against
// the reference, KdTreeFLANN for the closest distance), on the same VGA frames of the demo project's
// mug_4 demonstration; and whole demo recordings observed. One core; BENCHMARK_MAIN lives in
// grasp_bench.cpp.
#include <algorithm>
#include <filesystem>
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/filters/passthrough.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/octree/octree_pointcloud_changedetector.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include "demo_recording.h"
#include "perception/observer.h"
#include "perception/scene_model.h"
#include "rgbd/recording.h"

namespace fs = std::filesystem;
using namespace grasp;

namespace {

struct Fixture {
    std::unique_ptr<rgbd::RecordingReader> reader;
    std::vector<rgbd::RgbdFrame> frames;  // hand frames, decoded once
    std::unique_ptr<perception::SceneModel> scene;
    perception::ObserveOptions options;
    std::string error;
};

Fixture& fixture() {
    static Fixture f = [] {
        Fixture x;
        const fs::path rec = fs::path(GRASP_SOURCE_DIR) / "projects/demo/recordings/mug_4";
        if (!fs::exists(rec / "recording.json")) {
            x.error = "no " + rec.string() + " (run grasp-studio prepare projects/demo)";
            return x;
        }
        x.reader = std::make_unique<rgbd::RecordingReader>(rec);
        const int ref = perception::chooseReferenceFrame(*x.reader, x.options.scene);
        x.scene = std::make_unique<perception::SceneModel>(
            perception::buildSceneModel(*x.reader, ref, x.options.scene));
        for (int i = 30; i < std::min(x.reader->frameCount(), 70); i += 4) x.frames.push_back(x.reader->readFrame(i));
        return x;
    }();
    return f;
}

using CloudT = pcl::PointCloud<pcl::PointXYZRGB>;

CloudT::Ptr toCloudW(const rgbd::RgbdFrame& f, const rgbd::RecordingInfo& info) {
    CloudT::Ptr c(new CloudT);
    c->reserve(f.depth_mm.total());
    for (int v = 0; v < f.depth_mm.rows; ++v)
        for (int u = 0; u < f.depth_mm.cols; ++u) {
            const auto d = f.depth_mm.at<std::uint16_t>(v, u);
            if (!d) continue;
            const Eigen::Vector3d p = info.X_WC * info.intrinsics.backProject(u, v, info.depth_unit_m * d);
            pcl::PointXYZRGB q;
            q.x = float(p.x()), q.y = float(p.y()), q.z = float(p.z());
            const cv::Vec3b c3 = f.color.at<cv::Vec3b>(v, u);
            q.r = c3[2], q.g = c3[1], q.b = c3[0];
            c->push_back(q);
        }
    return c;
}

CloudT::Ptr passThrough(const CloudT::Ptr& in, const project::WorkArea& a) {
    CloudT::Ptr a1(new CloudT), a2(new CloudT), a3(new CloudT);
    pcl::PassThrough<pcl::PointXYZRGB> pass;
    pass.setInputCloud(in);
    pass.setFilterFieldName("x");
    pass.setFilterLimits(float(a.min_W.x()), float(a.max_W.x()));
    pass.filter(*a1);
    pass.setInputCloud(a1);
    pass.setFilterFieldName("y");
    pass.setFilterLimits(float(a.min_W.y()), float(a.max_W.y()));
    pass.filter(*a2);
    pass.setInputCloud(a2);
    pass.setFilterFieldName("z");
    pass.setFilterLimits(float(a.min_W.z()), float(a.max_W.z()));
    pass.filter(*a3);
    return a3;
}

// Removes the table plane (RANSAC, 1 cm) and returns what is above it.
CloudT::Ptr removeTable(const CloudT::Ptr& in) {
    pcl::SACSegmentation<pcl::PointXYZRGB> seg;
    seg.setModelType(pcl::SACMODEL_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(0.01);
    seg.setMaxIterations(100);
    seg.setInputCloud(in);
    pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
    pcl::ModelCoefficients coefficients;
    seg.segment(*inliers, coefficients);
    pcl::ExtractIndices<pcl::PointXYZRGB> extract;
    extract.setInputCloud(in);
    extract.setIndices(inliers);
    extract.setNegative(true);
    CloudT::Ptr out(new CloudT);
    extract.filter(*out);
    return out;
}

}  // namespace

static void BM_ObserveFrame(benchmark::State& state) {
    Fixture& f = fixture();
    if (!f.error.empty()) {
        state.SkipWithError(f.error.c_str());
        return;
    }
    perception::FrameObserver observer(*f.scene, f.options);
    std::vector<std::uint8_t> hidden;
    size_t i = 0, seen = 0;
    for (auto _ : state) {
        const auto h = observer.observe(f.frames[i++ % f.frames.size()], &hidden);
        seen += h.seen;
        benchmark::DoNotOptimize(h);
    }
    state.counters["hand_seen"] = double(seen) / double(state.iterations());
}
BENCHMARK(BM_ObserveFrame)->Unit(benchmark::kMillisecond);

// Each step of BM_ObserveFrame on its own: the same frames, the step's time alone (manual time,
// per frame), so the steps add up to the frame.
static void BM_ObserveFrameStep(benchmark::State& state, int step) {
    Fixture& f = fixture();
    if (!f.error.empty()) {
        state.SkipWithError(f.error.c_str());
        return;
    }
    perception::FrameObserver observer(*f.scene, f.options);
    observer.enableProfile(true);
    std::vector<std::uint8_t> hidden;
    size_t i = 0;
    double before = 0.0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(observer.observe(f.frames[i++ % f.frames.size()], &hidden));
        const double after = observer.profile().seconds[static_cast<size_t>(step)];
        state.SetIterationTime(after - before);
        before = after;
    }
}
static const bool kObserveFrameStepsRegistered = [] {
    for (int step = 0; step < perception::FrameObserverProfile::kSteps; ++step)
        benchmark::RegisterBenchmark(
            (std::string("BM_ObserveFrameStep/") + perception::FrameObserverProfile::stepName(step)).c_str(),
            BM_ObserveFrameStep, step)
            ->UseManualTime()
            ->Iterations(200)  // a fixed count: the short steps would otherwise run for minutes of real time
            ->Unit(benchmark::kMicrosecond);
    return true;
}();

static void BM_NaivePclPipelineFrame(benchmark::State& state) {
    Fixture& f = fixture();
    if (!f.error.empty()) {
        state.SkipWithError(f.error.c_str());
        return;
    }
    const auto& info = f.reader->info();
    const perception::SkinRule skin;
    // The reference: object points above the table, once; the kd-tree on them, once.
    const CloudT::Ptr reference = removeTable(
        passThrough(toCloudW(f.reader->readFrame(f.scene->reference_frame), info), f.options.scene.work_area));
    pcl::KdTreeFLANN<pcl::PointXYZRGB> kdtree;
    kdtree.setInputCloud(reference);
    size_t i = 0;
    double closest_sum = 0;
    for (auto _ : state) {
        const CloudT::Ptr current = removeTable(
            passThrough(toCloudW(f.frames[i++ % f.frames.size()], info), f.options.scene.work_area));
        pcl::octree::OctreePointCloudChangeDetector<pcl::PointXYZRGB> octree(0.01);
        octree.setInputCloud(reference);
        octree.addPointsFromInputCloud();
        octree.switchBuffers();
        octree.setInputCloud(current);
        octree.addPointsFromInputCloud();
        std::vector<int> changed;
        octree.getPointIndicesFromNewVoxels(changed);
        float closest = 1e9f;
        std::vector<int> k(1);
        std::vector<float> d2(1);
        for (int idx : changed) {
            const auto& p = (*current)[idx];
            if (!skin(p.b, p.g, p.r)) continue;
            if (kdtree.nearestKSearch(p, 1, k, d2) > 0) closest = std::min(closest, d2[0]);
        }
        closest_sum += closest;
        benchmark::DoNotOptimize(closest);
    }
    benchmark::DoNotOptimize(closest_sum);
}
BENCHMARK(BM_NaivePclPipelineFrame)->Unit(benchmark::kMillisecond);

// A whole recording's observation, as `observe` without a database runs it: the demo's mug_4 (its
// hand beyond the sensor's range) and kettle_7 (its wrist enters nearer than the range: those frames
// are observed again with that skin placed by the hand's depth profile).
static void BM_ObserveRecording(benchmark::State& state) {
    const char* name = state.range(0) ? "kettle_7" : "mug_4";
    const auto rec = demoRecording(state, name);
    if (!rec) return;
    perception::Observation o;
    for (auto _ : state) {
        o = perception::observeRecording(*rec);
        benchmark::DoNotOptimize(o);
    }
    state.SetLabel(name);
    state.counters["frames"] = o.frame_count;
    state.counters["profile_placed_frames"] = static_cast<double>(std::count_if(
        o.track.begin(), o.track.end(), [](const perception::HandObservation& h) { return h.near_range_depth_m > 0; }));
}
BENCHMARK(BM_ObserveRecording)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
