// engine/perception without GL: analytic planes and scenes, the skin rule against the virtual
// Kinect's skin tones and its light-wood table, bad input, and the real PCL clouds against PCL's own
// RANSAC (skipped, saying so, when ../shared/data is absent).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include "core/errors.h"
#include "perception/kinect_noise.h"
#include "perception/near_range_depth.h"
#include "perception/observer.h"
#include "perception/pcd_io.h"
#include "perception/plane.h"
#include "perception/scene_model.h"
#include "perception/segmentation.h"
#include "perception/skin.h"
#include "support/golden_image.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;
using namespace grasp;
using namespace grasp::perception;

namespace {

fs::path pclDir() { return fs::path(test::sharedDataDir()) / "pcl"; }

cv::Vec3b bgr8(float r, float g, float b, float gain) {
    auto q = [&](float x) { return static_cast<std::uint8_t>(std::clamp(std::lround(x * gain * 255.0f), 0L, 255L)); };
    return {q(b), q(g), q(r)};
}

// The reference plane of PCL's SACSegmentation (plane model, RANSAC, 1 cm), as in PCL's tutorial.
Plane pclReferencePlane(const PcdCloud& c) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    for (const auto& p : c.points)
        if (std::isfinite(p.z())) cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setOptimizeCoefficients(true);
    seg.setModelType(pcl::SACMODEL_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(0.01);
    seg.setMaxIterations(1000);
    seg.setInputCloud(cloud);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coefficients;
    seg.segment(inliers, coefficients);
    const auto& v = coefficients.values;
    Plane p{Eigen::Vector3d(v[0], v[1], v[2]), v[3]};
    const double n = p.normal.norm();
    p.normal /= n;
    p.offset /= n;
    return p.orientedTowards(Eigen::Vector3d::Zero());
}

// A flat synthetic scene: a table z_W = -0.12 and a box on it, seen from the virtual Kinect's pose.
rgbd::RecordingInfo headCameraInfo() {
    rgbd::RecordingInfo info;
    info.X_WC.translation() = Eigen::Vector3d(0.178, 0.0, 0.553);
    info.X_WC.linear() =
        Eigen::Quaterniond(-0.13034657, 0.69498904, -0.69498904, 0.13034657).normalized().toRotationMatrix();
    info.frame_count = 1;
    return info;
}

// Ray-casts a table top (z = -0.12) and an axis-aligned box standing on it into a depth image.
rgbd::RgbdFrame renderFlatScene(const rgbd::RecordingInfo& info, const Eigen::Vector3d& box_min,
                                const Eigen::Vector3d& box_max, int index = 0) {
    rgbd::RgbdFrame f;
    f.index = index;
    f.depth_mm = cv::Mat::zeros(480, 640, CV_16UC1);
    f.color = cv::Mat(480, 640, CV_8UC3, cv::Scalar(115, 163, 204));  // light wood
    const Eigen::Vector3d o = info.X_WC.translation();
    for (int v = 0; v < 480; ++v)
        for (int u = 0; u < 640; ++u) {
            const Eigen::Vector3d ray_C = info.intrinsics.backProject(u, v, 1.0);
            const Eigen::Vector3d d = info.X_WC.linear() * ray_C;
            double best = 1e9;
            // Box (slab method).
            double t0 = 0, t1 = 1e9;
            bool hit = true;
            for (int k = 0; k < 3 && hit; ++k) {
                const double a = (box_min[k] - o[k]) / d[k], b = (box_max[k] - o[k]) / d[k];
                t0 = std::max(t0, std::min(a, b));
                t1 = std::min(t1, std::max(a, b));
                hit = t0 <= t1;
            }
            if (hit) best = t0;
            const double tt = (-0.12 - o.z()) / d.z();
            if (tt > 0 && tt < best) {
                const Eigen::Vector3d p = o + tt * d;
                if (p.x() > 0.1 && p.x() < 1.0 && std::abs(p.y()) < 0.65) best = tt;
            }
            if (best < 1e8) f.depth_mm.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(best * 1000.0));
        }
    return f;
}

// Makes `f` a skin-coloured occluder over `ref`: skin where f lies more than 2 cm in front of the
// reference, the reference's depth and colour elsewhere. Calls skin_pixel(u, v, depth_mm) for each
// skin pixel.
template <typename SkinPixel>
void paintSkinInFrontOf(rgbd::RgbdFrame& f, const rgbd::RgbdFrame& ref, SkinPixel skin_pixel) {
    for (int v = 0; v < 480; ++v)
        for (int u = 0; u < 640; ++u) {
            const auto a = f.depth_mm.at<std::uint16_t>(v, u), b = ref.depth_mm.at<std::uint16_t>(v, u);
            if (a && b && a + 20 < b) {
                f.color.at<cv::Vec3b>(v, u) = cv::Vec3b(115, 148, 204);
                skin_pixel(u, v, a);
            } else {
                f.depth_mm.at<std::uint16_t>(v, u) = b, f.color.at<cv::Vec3b>(v, u) = ref.color.at<cv::Vec3b>(v, u);
            }
        }
}

}  // namespace

TEST(KinectNoise, PublishedFigures) {
    EXPECT_NEAR(kinectSigmaZ(0.5), 0.0012 + 0.0019 * 0.01, 1e-12);
    EXPECT_NEAR(kinectSigmaZ(1.0), 0.0012 + 0.0019 * 0.36, 1e-12);  // about 1.9 mm at 1 m
    EXPECT_NEAR(kinectDepthStep(1.0), 2.85e-3, 1e-12);
    EXPECT_GT(depthChangeThreshold(1.0), depthChangeThreshold(0.5));
}

TEST(PlaneFit, RecoversAnalyticPlaneDespiteOutliers) {
    std::mt19937 rng(3);
    std::normal_distribution<float> noise(0.0f, 0.002f);
    std::uniform_real_distribution<float> uni(-0.5f, 0.5f);
    const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.8, -0.6).normalized();
    const double d = 0.55;
    const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i < 6000; ++i)
        pts.push_back((-d * n + uni(rng) * e1 + uni(rng) * e2 + noise(rng) * n).cast<float>());
    for (int i = 0; i < 4000; ++i) pts.emplace_back(uni(rng), uni(rng), 1.0f + uni(rng));  // 40 % outliers
    const auto fit = fitPlane(pts);
    ASSERT_TRUE(fit);
    const Plane p = fit->plane.normal.dot(n) < 0 ? Plane{-fit->plane.normal, -fit->plane.offset} : fit->plane;
    EXPECT_LT(planeAngleDeg(p, {n, d}), 0.3);
    EXPECT_NEAR(p.offset, d, 0.002);
    EXPECT_GE(fit->inliers, 5800);
    EXPECT_FALSE(fitPlane({}));
}

TEST(Skin, RuleHoldsAcrossSkinTonesAndRejectsLightWoodAndTheSleeve) {
    // The virtual Kinect's skin tones, from very light to very dark, and its table and sleeve
    // colours (engine/synth), under lighting from dim to bright.
    const float tones[][3] = {{0.96f, 0.80f, 0.69f}, {0.90f, 0.71f, 0.59f}, {0.80f, 0.58f, 0.45f},
                              {0.67f, 0.48f, 0.35f}, {0.50f, 0.34f, 0.24f}, {0.34f, 0.22f, 0.16f}};
    const SkinRule rule;
    for (float gain : {0.75f, 0.9f, 1.0f}) {  // below, the darkest tone falls under chroma_min
        for (const auto& t : tones) {
            const cv::Vec3b c = bgr8(t[0], t[1], t[2], gain);
            EXPECT_TRUE(rule(c[0], c[1], c[2])) << "tone " << t[0] << "," << t[1] << "," << t[2] << " gain " << gain;
        }
        const cv::Vec3b wood = bgr8(0.80f, 0.64f, 0.45f, gain), sleeve = bgr8(0.13f, 0.16f, 0.30f, gain),
                        grey = bgr8(0.50f, 0.52f, 0.55f, gain);
        EXPECT_FALSE(rule(wood[0], wood[1], wood[2])) << "light wood at gain " << gain;
        EXPECT_FALSE(rule(sleeve[0], sleeve[1], sleeve[2]));
        EXPECT_FALSE(rule(grey[0], grey[1], grey[2]));
    }
}

// The compiled rule answers as the rule does for every 8-bit colour: the default, the shaded-edge
// variant the observer grows with, and rules with bounds that cut through the middle of the ranges.
TEST(Skin, LookupAgreesWithTheRuleOnEveryColour) {
    SkinRule shaded;
    shaded.chroma_min = 16.0;
    SkinRule odd;
    odd.hue_min_deg = -3.5, odd.hue_max_deg = 41.25, odd.saturation_min = 0.333, odd.saturation_max = 0.5;
    odd.value_min = 0.2, odd.value_max = 0.9, odd.chroma_min = 7.5;
    SkinRule none;
    none.hue_min_deg = 30.0, none.hue_max_deg = 20.0;
    for (const SkinRule& rule : {SkinRule{}, shaded, odd, none}) {
        const SkinLookup lookup(rule);
        long disagreements = 0, skin = 0;
        for (int b = 0; b < 256; ++b)
            for (int g = 0; g < 256; ++g)
                for (int r = 0; r < 256; ++r) {
                    const bool expected = rule(std::uint8_t(b), std::uint8_t(g), std::uint8_t(r));
                    disagreements += expected != lookup(std::uint8_t(b), std::uint8_t(g), std::uint8_t(r));
                    skin += expected;
                }
        EXPECT_EQ(disagreements, 0) << "hue " << rule.hue_min_deg << "-" << rule.hue_max_deg << ", chroma "
                                    << rule.chroma_min;
        if (rule.hue_min_deg < rule.hue_max_deg) {
            EXPECT_GT(skin, 10000);  // the rules above pass many colours: the test compares something
        } else {
            EXPECT_EQ(skin, 0);
        }
    }
}

TEST(Skin, LearnedModelSeparatesItsSamplesAndRoundTripsThroughJson) {
    cv::Mat img(20, 20, CV_8UC3, cv::Scalar(200, 120, 40)), mask = cv::Mat::zeros(20, 20, CV_8UC1);
    img(cv::Rect(0, 0, 10, 20)).setTo(cv::Scalar(115, 148, 204));
    mask(cv::Rect(0, 0, 10, 20)).setTo(255);
    SkinColourModel m;
    EXPECT_FALSE(m.trained());
    m.addSamples(img, mask);
    EXPECT_TRUE(m.isSkin(115, 148, 204));
    EXPECT_FALSE(m.isSkin(200, 120, 40));
    const SkinColourModel back = SkinColourModel::fromJson(m.toJson(), "skin.json");
    EXPECT_NEAR(back.skinProbability(115, 148, 204), m.skinProbability(115, 148, 204), 1e-12);
    nlohmann::json bad = m.toJson();
    bad["threshold"] = 2.0;
    EXPECT_THROW(SkinColourModel::fromJson(bad, "skin.json"), InputError);
    EXPECT_THROW(m.addSamples(img, cv::Mat::zeros(3, 3, CV_8UC1)), InputError);
}

TEST(Segmentation, TableAndOneBoxOnIt) {
    const rgbd::RecordingInfo info = headCameraInfo();
    const rgbd::RgbdFrame f = renderFlatScene(info, {0.32, -0.04, -0.12}, {0.40, 0.04, -0.02});
    SceneModelOptions o;
    const SceneModel m = buildSceneModel({f}, info, o, "flat");
    EXPECT_LT(std::acos(std::min(1.0, m.table_W.normal.z())) * 180 / M_PI, 0.5);
    EXPECT_NEAR(-m.table_W.offset, -0.12, 0.002);
    ASSERT_EQ(m.objects.size(), 1u);
    EXPECT_NEAR(m.object_max_W.z(), -0.02, 0.005);
    EXPECT_NEAR(m.object_min_W.x(), 0.32, 0.01);
    EXPECT_NEAR(m.object_min_W.y(), -0.04, 0.01);
    EXPECT_NEAR(m.object_max_W.y(), 0.04, 0.01);
}

// The object's unseen sides: the camera, in front of the box and above it, sees its top and front
// face; its far face and the sides it looks past must come from the hidden volume under the top.
TEST(SceneModel, HiddenVolumeFillsTheBoxsUnseenSidesAndNothingOutside) {
    const rgbd::RecordingInfo info = headCameraInfo();
    const Eigen::Vector3d lo(0.32, -0.04, -0.12), hi(0.40, 0.04, -0.02);
    const SceneModel m = buildSceneModel({renderFlatScene(info, lo, hi)}, info, SceneModelOptions{}, "flat");
    ASSERT_FALSE(m.object_hidden_W.empty());
    const double step = SceneModelOptions{}.hidden_step_m;
    for (const auto& p : m.object_hidden_W) {
        ASSERT_TRUE((p.cast<double>().array() >= lo.array() - step).all() &&
                    (p.cast<double>().array() <= hi.array() + step).all())
            << "hidden sample outside the box: " << p.transpose();
    }
    auto nearest = [](const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3d& q) {
        double best = 1e9;
        for (const auto& p : points) best = std::min(best, (p.cast<double>() - q).norm());
        return best;
    };
    // The far face (x = 0.40) below its top edge: nothing seen is near, the hidden volume is.
    for (double y = -0.03; y <= 0.03; y += 0.015)
        for (double z = -0.10; z <= -0.04; z += 0.02) {
            const Eigen::Vector3d q(0.40, y, z);
            EXPECT_GT(nearest(m.object_points_W, q), 0.015) << q.transpose();
            EXPECT_LT(nearest(m.object_hidden_W, q), 0.007) << q.transpose();
        }
    // Free space the camera sees: in front of the front face and beside the box.
    EXPECT_GT(nearest(m.object_hidden_W, {0.30, 0.0, -0.06}), 0.015);
    EXPECT_GT(nearest(m.object_hidden_W, {0.36, 0.07, -0.10}), 0.015);
}

// The contact box is made of extremes of the object's points, and the extremes of a thousand noisy
// readings lie well out of the surface: the box's flat top, read through 2 mm of depth noise, must
// still top out within 1.5 mm of its true height once the points are averaged over the surface.
TEST(SceneModel, ObjectPointsAreSmoothedSoTheirExtremesStayOnTheSurface) {
    const rgbd::RecordingInfo info = headCameraInfo();
    const Eigen::Vector3d lo(0.32, -0.04, -0.12), hi(0.40, 0.04, -0.02);
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0.0, 2.0);
    std::vector<rgbd::RgbdFrame> frames;
    for (int i = 0; i < 5; ++i) {
        rgbd::RgbdFrame f = renderFlatScene(info, lo, hi, i);
        // A plain loop: forEach runs in parallel, and one generator must not be shared by threads.
        for (std::uint16_t& d : cv::Mat_<std::uint16_t>(f.depth_mm))
            if (d) d = static_cast<std::uint16_t>(std::lround(d + noise(rng)));
        frames.push_back(f);
    }
    auto topExtremes = [&](const SceneModelOptions& o) {
        const SceneModel m = buildSceneModel(frames, info, o, "noisy");
        double z_max = -1e9;
        int top = 0;
        for (const auto& p : m.object_points_W) {
            // The top's inside, away from its edges.
            if (p.x() < lo.x() + 0.01 || p.x() > hi.x() - 0.01 || std::abs(p.y()) > hi.y() - 0.01 ||
                p.z() < hi.z() - 0.01)
                continue;
            z_max = std::max(z_max, static_cast<double>(p.z()));
            ++top;
        }
        EXPECT_GT(top, 1000);
        return std::make_pair(z_max, m);
    };
    const auto [z_smoothed, m] = topExtremes(SceneModelOptions{});
    EXPECT_LT(z_smoothed - hi.z(), 0.0015) << "the top's highest point above the true top, m";
    // The box keeps its extent: the band keeps the table out of the points at its edges.
    EXPECT_NEAR(m.object_max_W.y(), hi.y(), 0.005);
    EXPECT_NEAR(m.object_min_W.y(), lo.y(), 0.005);
    SceneModelOptions raw;
    raw.object_smooth_radius_px = 0;
    EXPECT_GT(topExtremes(raw).first - hi.z(), 0.002) << "each pixel's own reading: the noise this undoes";
}

TEST(Segmentation, BadInputGivesClearErrors) {
    const rgbd::RecordingInfo info = headCameraInfo();
    SceneModelOptions o;
    rgbd::RgbdFrame f = renderFlatScene(info, {0.32, -0.04, -0.12}, {0.40, 0.04, -0.02});
    // All-invalid depth.
    rgbd::RgbdFrame empty = f;
    empty.depth_mm = cv::Mat(480, 640, CV_16UC1, cv::Scalar(0));  // a new buffer (MatExpr would write into f's)
    try {
        buildSceneModel({empty}, info, o, "rec");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no valid reading"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("reference frame 0"), std::string::npos) << e.what();
    }
    // No reference frame at all.
    EXPECT_THROW(buildSceneModel({}, info, o, "rec"), InputError);
    // An empty work area (a box where nothing is).
    SceneModelOptions far = o;
    far.work_area.min_W = {2.0, 2.0, 2.0};
    far.work_area.max_W = {2.5, 2.5, 2.5};
    try {
        buildSceneModel({f}, info, far, "rec");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("work area"), std::string::npos) << e.what();
    }
    // A table and nothing on it.
    const rgbd::RgbdFrame bare = renderFlatScene(info, {5, 5, 5}, {5.1, 5.1, 5.1});
    try {
        buildSceneModel({bare}, info, o, "rec");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no object"), std::string::npos) << e.what();
    }
    // A camera pose with NaN, a wrong depth type.
    rgbd::RecordingInfo nan = info;
    nan.X_WC.translation().x() = std::nan("");
    EXPECT_THROW(buildSceneModel({f}, nan, o, "rec"), InputError);
    rgbd::RgbdFrame wrong = f;
    wrong.depth_mm.convertTo(wrong.depth_mm, CV_32F);
    EXPECT_THROW(buildSceneModel({wrong}, info, o, "rec"), InputError);
    // NaN points in a cloud are skipped; a cloud of NaN only is an error.
    std::vector<Eigen::Vector3f> nans(1000, Eigen::Vector3f::Constant(std::nanf("")));
    EXPECT_THROW(segmentScene(nans, {}, "cloud"), InputError);
}

TEST(Observer, FlatSceneWithAnOccluderInFrontGivesNoSkinHandButHiddenPoints) {
    const rgbd::RecordingInfo info = headCameraInfo();
    const rgbd::RgbdFrame ref = renderFlatScene(info, {0.32, -0.04, -0.12}, {0.40, 0.04, -0.02});
    ObserveOptions o;
    const SceneModel m = buildSceneModel({ref}, info, o.scene, "flat");
    FrameObserver obs(m, o);
    std::vector<std::uint8_t> hidden;
    EXPECT_FALSE(obs.observe(ref, &hidden).seen);
    EXPECT_EQ(std::count(hidden.begin(), hidden.end(), 1), 0);
    // A skin-coloured slab 5 cm above the box: a hand, close to the object, hiding part of it.
    rgbd::RgbdFrame f = renderFlatScene(info, {0.30, -0.02, 0.03}, {0.36, 0.02, 0.05}, 1);
    paintSkinInFrontOf(f, ref, [](int, int, std::uint16_t) {});
    const HandObservation h = obs.observe(f, &hidden);
    ASSERT_TRUE(h.seen);
    EXPECT_NEAR(h.centroid_W.x(), 0.33, 0.01);
    EXPECT_NEAR(h.centroid_W.y(), 0.0, 0.005);
    EXPECT_NEAR(h.centroid_W.z(), 0.045, 0.008);    // mostly the slab's top, as the camera sees it from above
    EXPECT_NEAR(h.object_distance_m, 0.054, 0.01);  // slab's front bottom edge to the box's top front edge
    EXPECT_GT(std::count(hidden.begin(), hidden.end(), 1), 100);
}

// Next to the hand, something in front of the object hides it when it is skin the colour rule
// missed (a shaded edge), not when it is the sleeve: only the hand counts, as in truth. A missing
// reading there hides it only where the colour has changed too: in the projector's shadow beside a
// finger the camera still sees the object. A slab in front of the box, skin on its left, the rest
// either navy (a sleeve) or a pale reddish grey that the skin rule rejects, or, with no reading,
// either that grey or the object's own colour.
TEST(Observer, NextToTheHandOnlyMissedSkinHidesTheObject) {
    const rgbd::RecordingInfo info = headCameraInfo();
    const rgbd::RgbdFrame ref = renderFlatScene(info, {0.32, -0.04, -0.12}, {0.40, 0.04, -0.02});
    ObserveOptions o;
    const SceneModel m = buildSceneModel({ref}, info, o.scene, "flat");
    const rgbd::RgbdFrame slab = renderFlatScene(info, {0.30, -0.02, 0.03}, {0.36, 0.02, 0.05}, 1);
    int u_lo = 640, u_hi = 0;
    for (int v = 0; v < 480; ++v)
        for (int u = 0; u < 640; ++u) {
            const auto a = slab.depth_mm.at<std::uint16_t>(v, u), b = ref.depth_mm.at<std::uint16_t>(v, u);
            if (a && b && a + 20 < b) u_lo = std::min(u_lo, u), u_hi = std::max(u_hi, u);
        }
    ASSERT_LT(u_lo, u_hi);
    const int u_mid = (u_lo + u_hi) / 2;
    const cv::Vec3b missed_skin(150, 150, 165), navy(90, 30, 20), object_colour(0, 0, 0);
    auto hiddenBesideTheHand = [&](const cv::Vec3b& rest, bool reading,
                                   int colour_change = ObserveOptions{}.colour_change) {
        ObserveOptions with = o;
        with.colour_change = colour_change;
        FrameObserver obs(m, with);
        rgbd::RgbdFrame f = slab;  // its images are shared: copy them before changing them
        f.depth_mm = slab.depth_mm.clone();
        f.color = slab.color.clone();
        for (int v = 0; v < 480; ++v)
            for (int u = 0; u < 640; ++u) {
                const auto a = f.depth_mm.at<std::uint16_t>(v, u), b = ref.depth_mm.at<std::uint16_t>(v, u);
                if (a && b && a + 20 < b && u < u_mid) {
                    f.color.at<cv::Vec3b>(v, u) = cv::Vec3b(115, 148, 204);
                } else if (a && b && a + 20 < b) {
                    f.color.at<cv::Vec3b>(v, u) = rest == object_colour ? ref.color.at<cv::Vec3b>(v, u) : rest;
                    if (!reading) f.depth_mm.at<std::uint16_t>(v, u) = 0;
                } else {
                    f.depth_mm.at<std::uint16_t>(v, u) = b, f.color.at<cv::Vec3b>(v, u) = ref.color.at<cv::Vec3b>(v, u);
                }
            }
        std::vector<std::uint8_t> hidden;
        EXPECT_TRUE(obs.observe(f, &hidden).seen);
        int n = 0;
        for (size_t i = 0; i < m.object_pixels.size(); ++i) {
            const int u = m.object_pixels[i] % 640;
            n += hidden[i] && u >= u_mid + 1 && u <= u_mid + o.hidden_near_px;
        }
        return n;
    };
    EXPECT_GT(hiddenBesideTheHand(missed_skin, true), 20) << "skin the colour rule missed";
    EXPECT_EQ(hiddenBesideTheHand(navy, true), 0) << "a navy sleeve";
    EXPECT_GT(hiddenBesideTheHand(missed_skin, false), 20) << "skin without a reading";
    EXPECT_EQ(hiddenBesideTheHand(object_colour, false), 0) << "no reading, the object in sight";
    EXPECT_GT(hiddenBesideTheHand(object_colour, false, -1), 20) << "the same, were the colour not looked at";
}

TEST(Observer, SkinWithoutAReadingJoinsTheHandAtItsNeighboursDepth) {
    const rgbd::RecordingInfo info = headCameraInfo();
    const rgbd::RgbdFrame ref = renderFlatScene(info, {0.32, -0.04, -0.12}, {0.40, 0.04, -0.02});
    ObserveOptions o;
    const SceneModel m = buildSceneModel({ref}, info, o.scene, "flat");
    FrameObserver obs(m, o);
    // A skin slab beside the box, 0.65 m from the camera, seen whole.
    rgbd::RgbdFrame f = renderFlatScene(info, {0.30, 0.06, -0.09}, {0.36, 0.10, -0.07}, 1);
    int u_lo = 640, u_hi = 0;
    paintSkinInFrontOf(f, ref, [&](int u, int, std::uint16_t) { u_lo = std::min(u_lo, u), u_hi = std::max(u_hi, u); });
    const HandObservation whole = obs.observe(f);
    ASSERT_TRUE(whole.seen);
    // The Kinect loses the slab's right half (as it loses thin fingers and grazing skin): the hand
    // keeps its pixels and nearly its centroid.
    rgbd::RgbdFrame lost = f;
    lost.depth_mm = f.depth_mm.clone();
    const int u_mid = (u_lo + u_hi) / 2;
    for (int v = 0; v < 480; ++v)
        for (int u = u_mid; u <= u_hi; ++u)
            if (lost.color.at<cv::Vec3b>(v, u) == cv::Vec3b(115, 148, 204)) lost.depth_mm.at<std::uint16_t>(v, u) = 0;
    const HandObservation h = obs.observe(lost);
    ASSERT_TRUE(h.seen);
    EXPECT_GT(h.pixels, whole.pixels * 95 / 100);
    EXPECT_LT((h.centroid_W - whole.centroid_W).norm(), 0.01);
    // Without any reading there is nothing to place it by: no hand.
    for (int v = 0; v < 480; ++v)
        for (int u = u_lo; u <= u_hi; ++u)
            if (lost.color.at<cv::Vec3b>(v, u) == cv::Vec3b(115, 148, 204)) lost.depth_mm.at<std::uint16_t>(v, u) = 0;
    EXPECT_FALSE(obs.observe(lost).seen);
}

TEST(Observer, SkinDeepInsideWhatTheSensorCannotReadIsNearerThanItsRange) {
    const rgbd::RecordingInfo info = headCameraInfo();
    const rgbd::RgbdFrame ref = renderFlatScene(info, {0.32, -0.04, -0.12}, {0.40, 0.04, -0.02});
    ObserveOptions o;
    const SceneModel m = buildSceneModel({ref}, info, o.scene, "flat");
    // A skin column (a hand raised towards the camera, its top seen whole), 0.43 m away at the top.
    rgbd::RgbdFrame f = renderFlatScene(info, {0.26, -0.02, -0.04}, {0.30, 0.02, 0.12}, 1);
    int nearer = 0, skin = 0;
    paintSkinInFrontOf(f, ref, [&](int, int, std::uint16_t depth_mm) { ++skin, nearer += depth_mm < 500; });
    ASSERT_GT(nearer, skin / 4) << "a good part of the column is nearer than the 0.5 m range";
    FrameObserver obs(m, o);
    const HandObservation whole = obs.observe(f);
    ASSERT_TRUE(whole.seen);
    // The Kinect reads nothing nearer than 0.5 m.
    rgbd::RgbdFrame kinect = f;
    kinect.depth_mm = f.depth_mm.clone();
    for (int v = 0; v < 480; ++v)
        for (int u = 0; u < 640; ++u)
            if (kinect.depth_mm.at<std::uint16_t>(v, u) < 500) kinect.depth_mm.at<std::uint16_t>(v, u) = 0;
    const HandObservation h = obs.observe(kinect);
    ASSERT_TRUE(h.seen);
    // At the nearest readings' depth, the unread top lies 5-7 cm too deep along its rays; just
    // inside the range it is still too deep, but less (the top is 0.43-0.47 m away).
    ObserveOptions off = o;
    off.near_range_band_m = -1.0;
    FrameObserver obs_off(m, off);
    const HandObservation h_off = obs_off.observe(kinect);
    ASSERT_TRUE(h_off.seen);
    const double error = (h.centroid_W - whole.centroid_W).norm(),
                 error_off = (h_off.centroid_W - whole.centroid_W).norm();
    std::printf("centroid error %.1f mm with the range rule, %.1f mm without\n", 1000 * error, 1000 * error_off);
    EXPECT_LT(error, 0.8 * error_off);
}

TEST(RealClouds, PlaneAgreesWithPclRansacAndTheMugIsOneObject) {
    const fs::path file = pclDir() / "table_scene_mug_stereo_textured.pcd";
    if (!fs::exists(file)) GTEST_SKIP() << "real data absent: " << file;
    const PcdCloud c = readPcd(file);
    ASSERT_TRUE(c.organized());
    const SceneSegmentation s = segmentScene(c.points, {}, file.string());
    const Plane ref = pclReferencePlane(c);
    EXPECT_LT(planeAngleDeg(s.plane, ref), 2.0);
    EXPECT_LT(std::abs(s.plane.offset - ref.offset), 0.01);
    ASSERT_GE(s.objects.size(), 1u);
    // The mug: one cluster, mug-sized (about 8-12 cm across, 8-12 cm high), far larger than any other.
    const ObjectCluster& mug = s.objects.front();
    EXPECT_GT(mug.height_m, 0.06);
    EXPECT_LT(mug.height_m, 0.16);
    EXPECT_LT((mug.max - mug.min).maxCoeff(), 0.2);
    for (size_t i = 1; i < s.objects.size(); ++i) EXPECT_LT(s.objects[i].points, mug.points / 10);
}

TEST(RealClouds, EveryOrganisedSceneAgreesWithPclAndHasAlmostNoSkin) {
    std::vector<fs::path> files = {pclDir() / "table_scene_mug_stereo_textured.pcd",
                                   pclDir() / "milk_cartoon_all_small_clorox.pcd"};
    if (!fs::exists(files[0])) GTEST_SKIP() << "real data absent: " << pclDir();
    for (const auto& e : fs::directory_iterator(pclDir() / "grabber_seq"))
        if (e.path().extension() == ".pcd") files.push_back(e.path());
    const SkinRule rule;
    for (const auto& file : files) {
        const PcdCloud c = readPcd(file);
        const SceneSegmentation s = segmentScene(c.points, {}, file.string());
        const Plane ref = pclReferencePlane(c);
        EXPECT_LT(planeAngleDeg(s.plane, ref), 2.0) << file;
        EXPECT_LT(std::abs(s.plane.offset - ref.offset), 0.01) << file;
        int finite = 0, skin = 0;
        for (size_t i = 0; i < c.points.size(); ++i)
            if (std::isfinite(c.points[i].z())) ++finite, skin += rule(c.bgr[i][0], c.bgr[i][1], c.bgr[i][2]);
        EXPECT_LT(double(skin) / finite, 0.02) << file;
    }
}

namespace {

// A PCD organised cloud in C as a Kinect frame (f = 525, c = (320, 240) per PCL's grabber files).
rgbd::RgbdFrame frameFromCloud(const PcdCloud& c, int index) {
    rgbd::RgbdFrame f;
    f.index = index;
    f.depth_mm = cv::Mat::zeros(c.height, c.width, CV_16UC1);
    f.color = cv::Mat::zeros(c.height, c.width, CV_8UC3);
    for (int v = 0; v < c.height; ++v)
        for (int u = 0; u < c.width; ++u) {
            const auto& p = c.points[size_t(v) * c.width + u];
            f.color.at<cv::Vec3b>(v, u) = c.bgr[size_t(v) * c.width + u];
            if (std::isfinite(p.z()))
                f.depth_mm.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(p.z() * 1000));
        }
    return f;
}

}  // namespace

TEST(RealClouds, MovingCameraFramesShowNoHand) {
    const fs::path dir = pclDir() / "grabber_seq";
    if (!fs::exists(dir)) GTEST_SKIP() << "real data absent: " << dir;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".pcd") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    ASSERT_EQ(files.size(), 3u);
    const PcdCloud c0 = readPcd(files[0]);
    // W: the floor plane found in the first frame is z_W = 0, z up; the work area is everything
    // up to 1 m above it within 3 m.
    const SceneSegmentation s = segmentScene(c0.points, {}, files[0].string());
    const Eigen::Vector3d z = s.plane.normal, x = z.unitOrthogonal(), y = z.cross(x);
    Eigen::Matrix3d R_WC;
    R_WC.row(0) = x.transpose();
    R_WC.row(1) = y.transpose();
    R_WC.row(2) = z.transpose();
    rgbd::RecordingInfo info;
    info.intrinsics.cx = 320;
    info.intrinsics.cy = 240;
    info.X_WC.linear() = R_WC;
    info.X_WC.translation() = Eigen::Vector3d(0, 0, s.plane.offset);  // the camera's height above the floor
    ObserveOptions o;
    o.scene.work_area.min_W = {-3, -3, -0.05};
    o.scene.work_area.max_W = {3, 3, 1.0};
    const SceneModel m = buildSceneModel({frameFromCloud(c0, 0)}, info, o.scene, files[0].string());
    EXPECT_LT(std::acos(std::min(1.0, m.table_W.normal.z())) * 180 / M_PI, 1.0);
    FrameObserver obs(m, o);
    for (int i = 0; i < 3; ++i) {
        const HandObservation h = obs.observe(frameFromCloud(readPcd(files[i]), i));
        EXPECT_FALSE(h.seen) << files[i] << ": " << h.pixels << " hand pixels";
    }
}

TEST(PcdIo, LabelCloudRoundTripsAndMissingFilesAreNamed) {
    test::TempDir dir("pcd");
    PcdCloud c;
    c.width = 2;
    c.height = 2;
    c.points = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, Eigen::Vector3f::Constant(std::nanf(""))};
    c.bgr.assign(4, cv::Vec3b(0, 0, 0));
    writeLabelPcd(dir.path() / "l.pcd", c, {0, 1, 2, 0});
    const PcdCloud back = readPcd(dir.path() / "l.pcd");
    EXPECT_EQ(back.width, 2);
    EXPECT_EQ(back.height, 2);
    EXPECT_FALSE(std::isfinite(back.points[3].z()));
    try {
        readPcd(dir.path() / "missing.pcd");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("missing.pcd"), std::string::npos);
    }
}

// ASCII clouds are read by our own parser (PCL's crashes on some malformed ones): a cloud PCL writes
// as ASCII reads back as PCL writes it, points, NaN and packed colour alike, as its binary form does.
TEST(PcdIo, AsciiCloudsReadBackAsTheirBinaryForm) {
    test::TempDir dir("pcd");
    pcl::PointCloud<pcl::PointXYZRGBA> cloud(3, 2);
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> coordinate(-2.0f, 2.0f);
    for (auto& p : cloud.points) {
        p.x = coordinate(rng), p.y = coordinate(rng), p.z = coordinate(rng);
        p.r = static_cast<std::uint8_t>(rng()), p.g = static_cast<std::uint8_t>(rng()),
        p.b = static_cast<std::uint8_t>(rng());
        p.a = 255;
    }
    cloud.points[4].x = cloud.points[4].y = cloud.points[4].z = std::nanf("");
    ASSERT_EQ(pcl::io::savePCDFileASCII((dir.path() / "a.pcd").string(), cloud), 0);
    ASSERT_EQ(pcl::io::savePCDFileBinary((dir.path() / "b.pcd").string(), cloud), 0);
    const PcdCloud ascii = readPcd(dir.path() / "a.pcd"), binary = readPcd(dir.path() / "b.pcd");
    EXPECT_EQ(ascii.width, 3);
    EXPECT_EQ(ascii.height, 2);
    EXPECT_TRUE(ascii.has_color);
    ASSERT_EQ(ascii.points.size(), binary.points.size());
    for (size_t i = 0; i < ascii.points.size(); ++i) {
        if (i == 4) {
            EXPECT_FALSE(std::isfinite(ascii.points[i].x()));
            continue;
        }
        EXPECT_NEAR((ascii.points[i] - binary.points[i]).norm(), 0.0f, 1e-6f) << "point " << i;
        EXPECT_EQ(ascii.bgr[i], binary.bgr[i]) << "point " << i;
        EXPECT_EQ(binary.bgr[i], cv::Vec3b(cloud.points[i].b, cloud.points[i].g, cloud.points[i].r));
    }
}

namespace {

// A hand's pixel depths along the view about their mean: a plate tilted away from the camera with
// knuckles raised towards it, 60 x 80 pixels, some 9 cm deep in all.
std::vector<float> handShapeOffsets(double depth_scale) {
    std::vector<float> z;
    for (int v = 0; v < 80; ++v)
        for (int u = 0; u < 60; ++u)
            z.push_back(
                static_cast<float>(depth_scale * (0.0009 * v - 0.012 * std::exp(-std::pow((u - 30) / 12.0, 2)))));
    double mean = 0;
    for (float x : z) mean += x;
    for (float& x : z) x -= static_cast<float>(mean / z.size());
    return z;
}

// The same hand centred at `centre_m`, as the Kinect reads it: what lies nearer than 0.5 m has no reading.
struct NearHand {
    std::vector<float> read_m;
    int pixels = 0, near_range = 0;
    double near_mean_m = 0, centre_m = 0;
};
NearHand nearHand(double centre_m, double depth_scale) {
    NearHand h;
    h.centre_m = centre_m;
    for (float o : handShapeOffsets(depth_scale)) {
        const double z = centre_m + o;
        ++h.pixels;
        if (z >= 0.5) {
            h.read_m.push_back(static_cast<float>(z));
        } else {
            ++h.near_range;
            h.near_mean_m += z;
        }
    }
    h.near_mean_m /= h.near_range;
    return h;
}

double centreWith(const NearHand& h, double near_depth_m) {
    double sum = h.near_range * near_depth_m;
    for (float z : h.read_m) sum += z;
    return sum / h.pixels;
}

}  // namespace

// Analytic: a hand centred at 0.465-0.49 m, mostly nearer than the range, against the profile of the same
// hand read at 0.6 m. Its unread part's depth and the hand's mean depth come back within a millimetre;
// just inside the range, the mean came out 8-25 mm too deep.
TEST(NearRangeDepth, TheProfileOfTheReadHandPlacesItsUnreadPart) {
    const std::vector<float> offsets = handShapeOffsets(1.0);
    std::vector<float> read_at_rest;
    for (float o : offsets) read_at_rest.push_back(0.6f + o);
    const DepthProfile profile(read_at_rest);
    ASSERT_EQ(profile.size(), offsets.size());
    EXPECT_LT(profile.at(0.0), profile.at(0.5));
    EXPECT_GT(profile.at(1.0) - profile.at(0.0), 0.08) << "the shape is meant to be some 9 cm deep";
    for (double centre : {0.465, 0.47, 0.48, 0.49}) {
        const NearHand h = nearHand(centre, 1.0);
        ASSERT_GT(h.near_range, h.pixels / 2) << centre;
        const auto depth = nearRangeDepth(profile, h.read_m, h.pixels, h.near_range, 0.49f);
        ASSERT_TRUE(depth) << centre;
        EXPECT_NEAR(*depth, h.near_mean_m, 0.001) << centre;
        EXPECT_NEAR(centreWith(h, *depth), centre, 0.001) << centre;
        std::printf("hand at %.3f m: mean depth %.2f mm off by the profile, %.1f mm just inside the range\n", centre,
                    std::abs(centreWith(h, *depth) - centre) * 1000, std::abs(centreWith(h, 0.49) - centre) * 1000);
        EXPECT_GT(std::abs(centreWith(h, 0.49) - centre), 0.008) << centre;
    }
    // A hand 20 % deeper than its profile (measured: 5-6 mm off, against 16-23 mm just inside the range).
    for (double centre : {0.47, 0.48}) {
        const NearHand h = nearHand(centre, 1.2);
        const auto depth = nearRangeDepth(profile, h.read_m, h.pixels, h.near_range, 0.49f);
        ASSERT_TRUE(depth) << centre;
        const double error = std::abs(centreWith(h, *depth) - centre), guessed = std::abs(centreWith(h, 0.49) - centre);
        std::printf("deeper hand at %.3f m: mean depth %.1f mm off by the profile, %.1f mm just inside the range\n",
                    centre, error * 1000, guessed * 1000);
        EXPECT_LT(error, 0.4 * guessed) << centre;
    }
}

// An unread part the profile would put beyond 1 cm inside the range keeps the observer's depth there
// (it cannot lie further than the range), and a frame without readings has nothing to place it by.
TEST(NearRangeDepth, NothingBeyondTheLimitOrWithoutReadings) {
    std::vector<float> read_at_rest;
    for (float o : handShapeOffsets(1.0)) read_at_rest.push_back(0.6f + o);
    const DepthProfile profile(read_at_rest);
    const NearHand grazing = nearHand(0.535, 1.0);  // only the knuckles, 0.495-0.5 m, unread
    ASSERT_GT(grazing.near_range, 0);
    ASSERT_GT(grazing.near_mean_m, 0.49);
    EXPECT_FALSE(nearRangeDepth(profile, grazing.read_m, grazing.pixels, grazing.near_range, 0.49f));
    const NearHand h = nearHand(0.46, 1.0);
    EXPECT_FALSE(nearRangeDepth(profile, {}, h.pixels, h.pixels, 0.49f));
    EXPECT_FALSE(nearRangeDepth(profile, h.read_m, h.pixels, 0, 0.49f));
}
