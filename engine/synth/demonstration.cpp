#include "synth/demonstration.h"
#include "synth/motion.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>

#include "core/errors.h"
#include "core/json_fields.h"
#include "geometry/triangle_mesh.h"
#include "grasp/grasp_types.h"
#include "grasp/table_one.h"
#include "render/renderer.h"

namespace fs = std::filesystem;

namespace grasp::synth {

using handpose::forearmDirection;
using handpose::handOrientation;
using handpose::HandPose;
using handpose::HandShape;
using handpose::kMaxWristBendRad;
using handpose::PosedHand;
using handpose::preGraspAngles;
using handpose::ThumbAngles;
using handpose::withinWristBend;
namespace {

using Eigen::Vector3d;
using grasping::ApproachGroup;

// Real skin tones from very light to very dark (linear RGB); hues stay close, lightness varies.
const Eigen::Vector3f kSkinTones[] = {{0.96f, 0.80f, 0.69f}, {0.90f, 0.71f, 0.59f}, {0.80f, 0.58f, 0.45f},
                                      {0.67f, 0.48f, 0.35f}, {0.50f, 0.34f, 0.24f}, {0.34f, 0.22f, 0.16f}};

Eigen::Vector3f skinTone(double t) {
    t = std::clamp(t, 0.0, 1.0) * 5.0;
    const int i = std::min(4, static_cast<int>(t));
    const float f = static_cast<float>(t - i);
    return (1.0f - f) * kSkinTones[i] + f * kSkinTones[i + 1];
}

// The most the hand (not the sleeve) is inside the object, metres (negative: clearance).
double penetration(const PosedHand& hand, const ObjectModel& object, const Eigen::Isometry3d& X_OW, int chain = -2,
                   bool with_support = true) {
    double worst = -1e9;
    for (const auto& s : hand.spheres(chain))
        worst = std::max(worst, s.radius - object.signedDistance(X_OW * s.center, with_support));
    return worst;
}

// The point `distance_m` from p_O towards the object's surface, along its distance gradient (O).
Vector3d towardsSurface(const ObjectModel& object, const Vector3d& p_O, double distance_m) {
    const double h = 1e-4;
    Vector3d gradient_O;
    for (int k = 0; k < 3; ++k) {
        const Vector3d e = h * Vector3d::Unit(k);
        gradient_O[k] = object.signedDistance(p_O + e, false) - object.signedDistance(p_O - e, false);
    }
    return gradient_O.norm() < 1e-12 ? p_O : Vector3d(p_O - distance_m * gradient_O.normalized());
}

// The hand's (not the sleeve's) point nearest the item, in W, and its distance to it (negative:
// inside): on the nearest collision sphere, towards the item (along the item's distance gradient).
struct NearestHandPoint {
    double distance_m;
    Vector3d point_W;
};
NearestHandPoint nearestHandPoint(const PosedHand& hand, const ObjectModel& object, const Eigen::Isometry3d& X_OW) {
    NearestHandPoint out{1e9, Vector3d::Zero()};
    geometry::CollisionSphere nearest{Vector3d::Zero(), 0.0};
    for (const auto& s : hand.spheres()) {
        const double d = object.signedDistance(X_OW * s.center, false) - s.radius;
        if (d < out.distance_m) out.distance_m = d, nearest = s;
    }
    out.point_W = X_OW.inverse() * towardsSurface(object, X_OW * nearest.center, nearest.radius);
    return out;
}

// The object surface the fingers and thumb touch in the hand's final grasp (W): where each of their
// collision spheres within `touch_m` of the object (or the nearest ones, where none is) meets it.
std::vector<Vector3d> touchedSurfaceW(const PosedHand& hand, const ObjectModel& object, const Eigen::Isometry3d& X_WO,
                                      double touch_m) {
    const Eigen::Isometry3d X_OW = X_WO.inverse();
    std::vector<std::pair<double, Vector3d>> gaps;  // (gap to the surface, sphere centre in O)
    for (int chain = 0; chain <= 4; ++chain)
        for (const auto& sphere : hand.spheres(chain)) {
            const Vector3d c_O = X_OW * sphere.center;
            gaps.emplace_back(object.signedDistance(c_O, false) - sphere.radius, c_O);
        }
    double nearest = 1e9;
    for (const auto& g : gaps) nearest = std::min(nearest, g.first);
    std::vector<Vector3d> touched;
    for (const auto& [gap, c_O] : gaps)
        if (gap <= std::max(nearest, 0.0) + touch_m)
            touched.push_back(X_WO * towardsSurface(object, c_O, object.signedDistance(c_O, false)));
    return touched;
}

// The fully closed angles the fingers move towards while grasping.
HandPose closedAngles(const HandPose& from) {
    HandPose closed = from;
    for (auto& f : closed.fingers) {
        f.mcp = 1.35;
        f.pip = 1.55;
        f.dip = 0.95;
    }
    closed.thumb.cmc_abduction = 0.05;  // the thumb swings in to oppose the fingers
    closed.thumb.cmc_flexion = 0.95;
    closed.thumb.mcp = 0.75;
    closed.thumb.ip = 0.95;
    return closed;
}

HandPose blendAngles(const HandPose& a, const HandPose& b, double s, int chain = -2) {
    HandPose out = a;
    for (int i = 0; i < 4; ++i) {
        if (chain != -2 && chain != i) continue;
        out.fingers[i].spread = a.fingers[i].spread + s * (b.fingers[i].spread - a.fingers[i].spread);
        out.fingers[i].mcp = a.fingers[i].mcp + s * (b.fingers[i].mcp - a.fingers[i].mcp);
        out.fingers[i].pip = a.fingers[i].pip + s * (b.fingers[i].pip - a.fingers[i].pip);
        out.fingers[i].dip = a.fingers[i].dip + s * (b.fingers[i].dip - a.fingers[i].dip);
    }
    if (chain == -2 || chain == 4) {
        out.thumb.cmc_abduction = a.thumb.cmc_abduction + s * (b.thumb.cmc_abduction - a.thumb.cmc_abduction);
        out.thumb.cmc_flexion = a.thumb.cmc_flexion + s * (b.thumb.cmc_flexion - a.thumb.cmc_flexion);
        out.thumb.mcp = a.thumb.mcp + s * (b.thumb.mcp - a.thumb.mcp);
        out.thumb.ip = a.thumb.ip + s * (b.thumb.ip - a.thumb.ip);
    }
    return out;
}

// A relaxed, nearly flat hand: how the hand looks as it enters the view.
HandPose relaxedAngles(const HandPose& like) {
    HandPose h = like;
    for (auto& f : h.fingers) {
        f.mcp = 0.10;
        f.pip = 0.15;
        f.dip = 0.10;
    }
    h.thumb = ThumbAngles{0.35, 0.05, 0.05, 0.05};
    return h;
}

// Smoothed random motion (tremor), one value per frame and axis, unit standard deviation.
std::vector<Vector3d> tremor(int frames, std::mt19937_64& rng) {
    std::normal_distribution<double> unit(0.0, 1.0);
    std::vector<Vector3d> out(frames, Vector3d::Zero());
    Vector3d state = Vector3d::Zero();
    for (int i = 0; i < frames; ++i) {
        state = 0.8 * state + 0.6 * Vector3d(unit(rng), unit(rng), unit(rng));
        out[i] = state;
    }
    return out;
}

cv::Mat labelImage(const cv::Mat& flat_bgr) {
    cv::Mat labels(flat_bgr.size(), CV_8UC1);
    for (int v = 0; v < flat_bgr.rows; ++v)
        for (int u = 0; u < flat_bgr.cols; ++u)
            labels.at<std::uint8_t>(v,
                                    u) = static_cast<std::uint8_t>(std::lround(flat_bgr.at<cv::Vec3b>(v, u)[2] / 50.0));
    return labels;
}

enum Label : std::uint8_t { kNothing = 0, kTable = 1, kObject = 2, kSkin = 3, kSleeve = 4 };
Eigen::Vector3f labelColor(Label l) { return {l * 50.0f / 255.0f, 0.0f, 0.0f}; }

nlohmann::json vec(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

TableArea demonstrationArea(int human_type) {
    grasping::checkHumanType(human_type);
    if (grasping::approachGroup(human_type) == ApproachGroup::Z) return {0.48, 0.56, -0.08, 0.08};
    return {0.32, 0.40, -0.08, 0.08};
}

Eigen::Isometry3d objectPoseW(const Eigen::Vector3d& pose, const TableScene& scene) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Vector3d(pose.x(), pose.y(), scene.table_top_z);
    X.linear() = Eigen::AngleAxisd(pose.z() * M_PI / 180.0, Vector3d::UnitZ()).toRotationMatrix();
    return X;
}

FinalGrasp planFinalGrasp(const ObjectModel& object, const Eigen::Isometry3d& X_WO, int human_type,
                          const HandShape& shape, std::uint64_t seed, double variation) {
    const GraspRegion* region = object.region(human_type);
    if (!region) {
        std::string known;
        for (const auto& r : object.regions) known += (known.empty() ? "" : ", ") + std::to_string(r.human_type);
        throw InputError("the paper demonstrates the " + object.name + " with human type(s) " + known + ", not " +
                         std::to_string(human_type));
    }
    std::mt19937_64 rng(seed ^ 0x5eedf00dULL);
    std::uniform_real_distribution<double> sym(-1.0, 1.0);
    const ApproachGroup group = grasping::approachGroup(human_type);
    const Vector3d a = grasping::approachDirectionW(group);

    FinalGrasp out;
    out.shape = shape;
    HandPose pose = preGraspAngles(human_type);
    for (auto& f : pose.fingers) {
        f.spread += 0.05 * variation * sym(rng);
        f.mcp += 0.12 * variation * sym(rng);
        f.pip += 0.12 * variation * sym(rng);
        f.dip += 0.08 * variation * sym(rng);
    }
    pose.thumb.cmc_abduction += 0.1 * variation * sym(rng);
    pose.clampToLimits();
    // Wrist rotation jitter (up to 15 degrees) about the palm normal.
    const Eigen::Matrix3d R_nominal = handOrientation(human_type);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(15.0 * M_PI / 180.0 * variation * sym(rng), R_nominal.col(2)) *
                              R_nominal;
    pose.X_WH.linear() = R;
    const Vector3d f = forearmDirection(human_type);
    const Vector3d jitter_axis = f.normalized().unitOrthogonal();
    pose.forearm_dir_W = withinWristBend(Eigen::AngleAxisd(15.0 * M_PI / 180.0 * variation * sym(rng), jitter_axis) * f,
                                         R, kMaxWristBendRad);

    // Put the grasp centre on the region, then back off along the approach until the open hand
    // clears the object by 2 mm.
    const Vector3d region_W = X_WO * region->center_O;
    const Vector3d center_H(graspCenterH(shape).x(), 0.0, graspCenterH(shape).z());
    pose.X_WH.translation() = region_W - R * center_H;
    const Eigen::Isometry3d X_OW = X_WO.inverse();
    for (int i = 0; i < 200; ++i) {
        const double pen = penetration(PosedHand(shape, pose), object, X_OW);
        if (pen <= -0.002) break;
        pose.X_WH.translation() -= a * std::max(pen + 0.002, 0.001);
    }
    out.pre_shape = pose;

    // Close each finger and the thumb until it touches the surface (within 0.5 mm).
    const HandPose closed = closedAngles(pose);
    HandPose final_pose = pose;
    for (int chain = 0; chain < 5; ++chain) {
        auto pen_at = [&](double s) {
            return penetration(PosedHand(shape, blendAngles(final_pose, closed, s, chain)), object, X_OW, chain);
        };
        double lo = 0.0, hi = -1.0;
        for (double s = 0.05; s <= 1.0 + 1e-9; s += 0.05) {
            if (pen_at(s) > 0.0) {
                hi = s;
                break;
            }
            lo = s;
        }
        if (hi > 0) {
            for (int it = 0; it < 12; ++it) {
                const double mid = 0.5 * (lo + hi);
                (pen_at(mid) > -0.0005 ? hi : lo) = mid;
            }
        }
        final_pose = blendAngles(final_pose, closed, lo, chain);
    }
    out.final_pose = final_pose;
    out.max_interpenetration_m = std::max(0.0, penetration(PosedHand(shape, final_pose), object, X_OW));
    return out;
}

DemoOptions demoOptionsFromJson(const nlohmann::json& j, const std::string& file, const std::string& where) {
    const JsonReader r(j, file, where);
    DemoOptions o;
    o.object = r.string("object");
    if (r.has("with_hand")) {
        if (!r.field("with_hand").is_boolean()) r.fail("with_hand", "must be true or false");
        o.with_hand = r.field("with_hand").get<bool>();
    }
    if (o.with_hand || r.has("grasp")) o.human_type = r.integer("grasp");
    if (r.has("seed")) o.seed = static_cast<std::uint64_t>(r.integer("seed"));
    if (r.has("object_pose")) o.object_pose = r.vector3("object_pose");
    if (r.has("frames")) o.frames = r.integer("frames");
    if (r.has("variation")) o.variation = r.number("variation");
    for (const char* flag : {"noise", "left_hand"}) {
        if (!r.has(flag)) continue;
        if (!r.field(flag).is_boolean()) r.fail(flag, "must be true or false");
        (std::string(flag) == "noise" ? o.noise : o.left_hand) = r.field(flag).get<bool>();
    }
    return o;
}

// Everything a demonstration needs between frames: the plan, the renderer and its meshes, the
// sensor's noise state, the writer, and the truth gathered so far.
struct DemonstrationJob::State {
    DemoOptions o;
    ObjectModel object;
    HandShape shape;
    FinalGrasp grasp;
    Eigen::Isometry3d X_WO;
    ApproachGroup group = ApproachGroup::X;
    Vector3d start_W, end_W, bow_dir;
    double bow = 0.0, tremor_m = 0.0;
    int approach_frames = 0, closing_frames = 0;
    std::vector<Vector3d> shake;
    HandPose relaxed;

    rgbd::RecordingInfo info;
    render::CameraView view;
    std::unique_ptr<render::Renderer> renderer;
    Eigen::Isometry3d X_WTable = Eigen::Isometry3d::Identity();
    std::unique_ptr<render::GpuMesh> table_gpu, object_gpu, marker_gpu;
    std::vector<std::unique_ptr<render::GpuMesh>> board_gpu;  // in W
    KinectNoiseOptions noise;
    double lighting_gain = 1.0;
    std::unique_ptr<NoiseRng> sensor_rng;
    std::unique_ptr<rgbd::RecordingWriter> writer;

    int next_frame = 0;
    nlohmann::json centroids = nlohmann::json::array();
    nlohmann::json distances =
        nlohmann::json::array();  // [frame, hand-item distance], what the approach end is judged by
    nlohmann::json closest = nlohmann::json::array();  // [frame, x, y, z, behind_m]: the hand's point nearest the item
    int approach_end = -1;
    cv::Mat final_clean_depth;
    cv::Mat final_labels;
    double final_distance = 1e9;

    // The table and the calibration board lying on it, in colour or flat in the table's label.
    void drawTable(render::Renderer& r, bool labelled) const {
        if (labelled) r.drawMeshFlat(*table_gpu, X_WTable, labelColor(kTable));
        else r.drawMesh(*table_gpu, X_WTable);
        for (const auto& marker : board_gpu) {
            if (labelled) r.drawMeshFlat(*marker, Eigen::Isometry3d::Identity(), labelColor(kTable));
            else r.drawMesh(*marker, Eigen::Isometry3d::Identity());
        }
    }

    // The hand's pose in frame i, or none before it enters.
    std::optional<HandPose> handPose(int i) const {
        const int k = o.object_only_frames;
        if (!o.with_hand || i < k) return std::nullopt;
        const int t = i - k;
        if (t < approach_frames) {
            const double s = minimumJerk(double(t) / (approach_frames - 1));
            const double fade = 1.0 - double(t) / (approach_frames - 1);               // tremor settles on arrival
            HandPose p = blendAngles(relaxed, grasp.pre_shape, minimumJerk(s / 0.7));  // pre-shaped by 70 %
            p.X_WH.translation() = start_W + s * (end_W - start_W) + bow * std::sin(M_PI * s) * bow_dir +
                                   tremor_m * fade * shake[i];
            return p;
        }
        if (t < approach_frames + closing_frames) {
            const double c = minimumJerk(double(t - approach_frames + 1) / closing_frames);
            return blendAngles(grasp.pre_shape, grasp.final_pose, c);
        }
        return grasp.final_pose;
    }
};

DemonstrationJob::DemonstrationJob(const DemoOptions& options, const fs::path& out) : s_(std::make_unique<State>()) {
    State& st = *s_;
    st.o = options;
    DemoOptions& o = st.o;
    st.object = makeObject(o.object);
    if (o.fps <= 0.0) throw InputError("fps must be positive");
    if (o.variation < 0.0 || o.variation > 1.0) throw InputError("variation must be within 0..1");
    if (!o.with_hand) {
        if (o.frames < 1 || o.frames > 100000) throw InputError("--frames must be within 1..100000");
        o.object_only_frames = o.frames;
    } else if (o.frames < o.object_only_frames + 30 || o.frames > 100000) {
        throw InputError("--frames must be at least " + std::to_string(o.object_only_frames + 30) + " (got " +
                         std::to_string(o.frames) + ")");
    }
    st.X_WO = objectPoseW(o.object_pose, o.scene);

    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> uniform(0.0, 1.0), sym(-1.0, 1.0);
    if (o.with_hand) {
        grasping::checkHumanType(o.human_type);
        st.shape.left = o.left_hand;
        st.shape.scale = 1.0 + 0.15 * o.variation * sym(rng);
        st.shape.skin = o.variation > 0 ? skinTone(uniform(rng)) : skinTone(0.3);
        st.grasp = planFinalGrasp(st.object, st.X_WO, o.human_type, st.shape, o.seed, o.variation);
        st.group = grasping::approachGroup(o.human_type);
        const Vector3d a = grasping::approachDirectionW(st.group);
        // The path: from D before the final wrist position, bowed sideways a little, with tremor.
        st.end_W = st.grasp.pre_shape.X_WH.translation();
        // From above the hand starts only 10 cm up: higher, it would come nearer the head camera
        // than the Kinect's 0.5 m minimum range and lose its depth.
        st.start_W = st.end_W - (st.group == ApproachGroup::Z ? 0.10 : 0.28) * a;
        st.bow_dir = st.group == ApproachGroup::Z ? Vector3d(-1, 0, 0) : Vector3d(0, 0, 1);
        // "A little curvature": up to 8 mm of bow over the approach keeps the path within a few
        // degrees of its chord, as a deliberate reach is.
        st.bow = (0.003 + 0.005 * uniform(rng)) * (o.variation > 0 ? 1.0 : 0.5);
        st.tremor_m = 0.0015 * std::max(0.3, o.variation);
        const int moving = o.frames - o.object_only_frames;
        st.approach_frames = std::max(10, static_cast<int>(0.5 * moving));
        st.closing_frames = std::max(4, static_cast<int>(0.15 * moving));
        st.shake = tremor(o.frames, rng);
        st.relaxed = relaxedAngles(st.grasp.pre_shape);
    }

    // The renderer, the Kinect and the scene's fixed parts.
    st.info.fps = o.fps;
    st.info.intrinsics = rgbd::PinholeIntrinsics::kinectV1();
    st.info.X_WC = o.camera.X_WC();
    st.info.source = "virtual-kinect";
    st.view.intrinsics = st.info.intrinsics;
    st.view.X_WC = st.info.X_WC;
    st.view.near_m = 0.05;
    st.view.far_m = 10.0;
    st.renderer = std::make_unique<render::Renderer>(st.info.intrinsics.width, st.info.intrinsics.height);
    st.X_WTable.translation() = Vector3d(o.scene.table_center.x(), o.scene.table_center.y(),
                                         o.scene.table_top_z - 0.5 * o.scene.table_size.z());
    geometry::TriangleMesh table_mesh = geometry::makeBox(o.scene.table_size.cast<float>());
    table_mesh.colors.assign(table_mesh.vertices.size(), o.scene.table_color);
    st.table_gpu = std::make_unique<render::GpuMesh>(table_mesh);
    // The object is loaded like any user mesh, through assimp.
    st.object_gpu = std::make_unique<render::GpuMesh>(geometry::loadMesh(objectAssetsDir() / (o.object + ".ply")));
    st.marker_gpu = std::make_unique<render::GpuMesh>(markerQuad(st.object.marker), markerTexture(st.object.marker));
    for (const MarkerSpec& m : o.board)
        st.board_gpu.push_back(std::make_unique<render::GpuMesh>(markerQuad(m), markerTexture(m)));
    st.noise.depth_noise = st.noise.color_noise = o.noise;
    st.lighting_gain = o.noise && o.with_hand ? 0.92 + 0.16 * uniform(rng) : 1.0;
    st.sensor_rng = std::make_unique<NoiseRng>(o.seed * 7919 + 17);
    if (!out.empty()) st.writer = std::make_unique<rgbd::RecordingWriter>(out, st.info);
}

DemonstrationJob::~DemonstrationJob() = default;

void renderFrameImages(DemonstrationJob::State& st, int i, std::optional<PosedHand>& hand, cv::Mat& color,
                       cv::Mat& clean_depth, cv::Mat& labels) {
    const std::optional<HandPose> pose = st.handPose(i);
    std::unique_ptr<render::GpuMesh> skin_gpu, sleeve_gpu;
    if (pose) {
        hand.emplace(st.shape, *pose);
        geometry::TriangleMesh skin = hand->skinMesh(), sleeve = hand->sleeveMesh();
        skin.colors.assign(skin.vertices.size(), st.shape.skin);
        sleeve.colors.assign(sleeve.vertices.size(), st.shape.sleeve);
        skin_gpu = std::make_unique<render::GpuMesh>(skin);
        sleeve_gpu = std::make_unique<render::GpuMesh>(sleeve);
    }
    render::Renderer& r = *st.renderer;
    const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
    // Colour and ideal depth.
    r.begin(st.view, st.o.scene.background);
    st.drawTable(r, false);
    r.drawMesh(*st.object_gpu, st.X_WO);
    r.drawMesh(*st.marker_gpu, st.X_WO);
    if (hand) {
        r.drawMesh(*skin_gpu, I);
        r.drawMesh(*sleeve_gpu, I);
    }
    r.finish();
    color = r.readColor();
    clean_depth = r.readDepth();
    if (!hand) return;
    // Labels: which surface each pixel sees.
    r.begin(st.view, {0, 0, 0});
    st.drawTable(r, true);
    r.drawMeshFlat(*st.object_gpu, st.X_WO, labelColor(kObject));
    r.drawMeshFlat(*st.marker_gpu, st.X_WO, labelColor(kObject));
    r.drawMeshFlat(*skin_gpu, I, labelColor(kSkin));
    r.drawMeshFlat(*sleeve_gpu, I, labelColor(kSleeve));
    r.finish();
    labels = labelImage(r.readColor());
}

SceneView DemonstrationJob::sceneView(int frame) {
    State& st = *s_;
    if (frame < 0 || frame >= st.o.frames)
        throw InputError("frame " + std::to_string(frame) + " is outside the demonstration's " +
                         std::to_string(st.o.frames) + " frames");
    std::optional<PosedHand> hand;
    cv::Mat color, clean_depth, labels;
    renderFrameImages(st, frame, hand, color, clean_depth, labels);
    if (labels.empty()) {  // no hand in view: the label pass of the table and the object alone
        render::Renderer& r = *st.renderer;
        r.begin(st.view, {0, 0, 0});
        st.drawTable(r, true);
        r.drawMeshFlat(*st.object_gpu, st.X_WO, labelColor(kObject));
        r.finish();
        labels = labelImage(r.readColor());
    }
    // The item alone: what it does not cover of the object's label is its marker board, flat on the
    // table (no real table scene has one).
    render::Renderer& r = *st.renderer;
    r.begin(st.view, {0, 0, 0});
    st.drawTable(r, true);
    r.drawMeshFlat(render::GpuMesh(st.object.mesh(1.0, false)), st.X_WO, labelColor(kObject));
    r.finish();
    const cv::Mat item = labelImage(r.readColor()) == kObject;
    SceneView view;
    view.marker_truth = (labels == kObject) & ~item;
    view.depth_mm = kinectDepth(clean_depth, st.info.intrinsics, st.noise, *st.sensor_rng);
    view.table_truth = labels == kTable;
    view.object_truth = (labels == kObject) & item;
    view.intrinsics = st.info.intrinsics;
    view.X_WC = st.info.X_WC;
    return view;
}

// The centroid of the visible skin surface in W, or nothing when under 20 pixels show skin.
std::optional<Vector3d> skinCentroidW(const DemonstrationJob::State& st, const cv::Mat& labels,
                                      const cv::Mat& clean_depth);

HandView DemonstrationJob::handView(int frames_before_approach_end) {
    State& st = *s_;
    if (!st.o.with_hand) throw InputError("a scene without a hand has no hand view");
    // The approach end from the hand's exact distance to the item, frame by frame, without rendering.
    int end = -1;
    for (int i = st.o.object_only_frames; i < st.o.frames && end < 0; ++i) {
        const PosedHand hand(st.shape, *st.handPose(i));
        if (-penetration(hand, st.object, st.X_WO.inverse(), -2, false) < 0.02) end = i;
    }
    if (end < 0) throw InputError("the hand never comes within 2 cm of the " + st.o.object);
    HandView view;
    view.approach_end_frame = end;
    view.frame = std::max(st.o.object_only_frames, end - frames_before_approach_end);
    view.intrinsics = st.info.intrinsics;
    view.X_WC = st.info.X_WC;
    std::optional<PosedHand> hand;
    cv::Mat clean_depth, labels;
    renderFrameImages(st, view.frame, hand, view.color, clean_depth, labels);
    view.skin_truth = labels == kSkin;
    const auto centroid = skinCentroidW(st, labels, clean_depth);
    if (!centroid) throw InputError("the hand is not in view at frame " + std::to_string(view.frame));
    view.hand_centroid_W = *centroid;
    kinectColor(view.color, st.lighting_gain, st.noise, *st.sensor_rng);
    view.depth_mm = kinectDepth(clean_depth, st.info.intrinsics, st.noise, *st.sensor_rng);
    return view;
}

std::optional<Vector3d> skinCentroidW(const DemonstrationJob::State& st, const cv::Mat& labels,
                                      const cv::Mat& clean_depth) {
    Vector3d sum = Vector3d::Zero();
    int count = 0;
    for (int v = 0; v < labels.rows; ++v)
        for (int u = 0; u < labels.cols; ++u) {
            const float z = clean_depth.at<float>(v, u);
            if (labels.at<std::uint8_t>(v, u) != kSkin || z <= 0) continue;
            sum += st.info.X_WC * st.info.intrinsics.backProject(u, v, z);
            ++count;
        }
    if (count < 20) return std::nullopt;
    return Vector3d(sum / count);
}

int DemonstrationJob::frameCount() const { return s_->o.frames; }
int DemonstrationJob::framesDone() const { return s_->next_frame; }
bool DemonstrationJob::done() const { return s_->next_frame >= s_->o.frames; }

// Renders frame i's colour (ideal), ideal depth and, when the hand is in view, the label image.
void renderFrameImages(DemonstrationJob::State& st, int i, std::optional<PosedHand>& hand, cv::Mat& color,
                       cv::Mat& clean_depth, cv::Mat& labels);

void DemonstrationJob::step() {
    State& st = *s_;
    if (done()) return;
    if (!st.writer) throw std::logic_error("this demonstration job renders views only");
    const int i = st.next_frame;
    std::optional<PosedHand> hand;
    rgbd::RgbdFrame frame;
    frame.index = i;
    cv::Mat clean_depth, labels;
    renderFrameImages(st, i, hand, frame.color, clean_depth, labels);

    if (hand) {
        // Truth: the centroid of the visible skin surface, in W.
        if (const auto c = skinCentroidW(st, labels, clean_depth)) st.centroids.push_back({i, c->x(), c->y(), c->z()});
        // Truth: the approach ends at the first frame the hand comes within 2 cm of the item.
        const NearestHandPoint nearest = nearestHandPoint(*hand, st.object, st.X_WO.inverse());
        const double distance_m = nearest.distance_m;
        if (st.approach_end < 0 && distance_m < 0.02) st.approach_end = i;
        st.distances.push_back({i, distance_m});
        // Whether the camera sees that point: how far it lies behind the surface seen at its pixel (a
        // finger's far side, the thumb under the hand), which no observer can measure.
        const Vector3d& p_W = nearest.point_W;
        const Vector3d p_C = st.info.X_WC.inverse() * p_W;
        const auto& K = st.info.intrinsics;
        nlohmann::json behind_m;  // null: out of the image
        if (p_C.z() > 0) {
            const Eigen::Vector2d px = K.project(p_C);
            const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
            if (u >= 0 && v >= 0 && u < K.width && v < K.height && clean_depth.at<float>(v, u) > 0)
                behind_m = std::max(0.0, p_C.z() - clean_depth.at<float>(v, u));
        }
        st.closest.push_back({i, p_W.x(), p_W.y(), p_W.z(), behind_m});
        if (i == st.o.frames - 1) {
            st.final_clean_depth = clean_depth.clone();
            st.final_labels = labels;
            st.final_distance = distance_m;
        }
    }
    kinectColor(frame.color, st.lighting_gain, st.noise, *st.sensor_rng);
    frame.depth_mm = kinectDepth(clean_depth, st.info.intrinsics, st.noise, *st.sensor_rng);
    st.writer->writeFrame(frame);
    ++st.next_frame;
}

nlohmann::json DemonstrationJob::finish() {
    State& st = *s_;
    if (!st.writer) throw std::logic_error("this demonstration job renders views only");
    while (!done()) step();
    const DemoOptions& o = st.o;
    const ObjectModel& object = st.object;
    nlohmann::json truth = {
        {"format", "grasp-studio-truth"},
        {"version", 1},
        {"object", o.object},
        {"X_WO", poseToJson(st.X_WO)},
        {"marker",
         {{"dictionary", "DICT_4X4_50"},
          {"id", object.marker.id},
          {"size_m", object.marker.size_m},
          {"X_OM", poseToJson(object.marker.X_OM)}}},
        {"seed", o.seed},
        {"noise", o.noise},
        {"variation", o.variation},
        {"object_only_frames", o.object_only_frames},
    };
    if (o.with_hand) {
        // Truth: the surface of the item (not its marker board) the hand hides from the camera in
        // the final grasp, where the Kinect reads it before the hand comes: the paper's hidden
        // reference points, noise free. Surface no Kinect reads (a side seen almost edge-on, a
        // sliver of a pixel or two; a step in depth where one part meets another's edge in the
        // image) does not count: a finger in front of it would put the true contacts centimetres
        // from any surface the observer can read. Only the hand counts: where the sleeve hides the
        // object, nothing touches it.
        render::Renderer& r = *st.renderer;
        r.begin(st.view, {0, 0, 0});
        r.drawMesh(render::GpuMesh(object.mesh(1.0, false)), st.X_WO);
        r.finish();
        const cv::Mat object_depth = r.readDepth();
        r.begin(st.view, {0, 0, 0});  // the reference: the scene without the hand
        st.drawTable(r, false);
        r.drawMesh(*st.object_gpu, st.X_WO);
        r.drawMesh(*st.marker_gpu, st.X_WO);
        r.finish();
        const cv::Mat reference_depth = r.readDepth();
        // Read both in the reference and on the item alone: the reference alone would take a box's
        // side seen almost edge-on, where it meets the table in the image, for surface facing the
        // camera (the central differences there mix in the table).
        const cv::Mat read_in_reference = kinectReadable(reference_depth, st.info.intrinsics, st.noise);
        const cv::Mat read_on_item = kinectReadable(object_depth, st.info.intrinsics, st.noise);
        grasping::Extremes extremes{Vector3d::Constant(1e9), Vector3d::Constant(-1e9)};
        int occluded = 0;
        for (int v = 0; v < object_depth.rows; ++v)
            for (int u = 0; u < object_depth.cols; ++u) {
                const float zo = object_depth.at<float>(v, u), zs = st.final_clean_depth.at<float>(v, u);
                if (zo <= 0 || zs <= 0 || zs > zo - 0.003f || st.final_labels.at<std::uint8_t>(v, u) != kSkin) continue;
                // Seen in the reference (nothing before it there) and read there.
                if (std::abs(reference_depth.at<float>(v, u) - zo) > 0.001f ||
                    !read_in_reference.at<std::uint8_t>(v, u) || !read_on_item.at<std::uint8_t>(v, u))
                    continue;
                const Vector3d p = st.info.X_WC * st.info.intrinsics.backProject(u, v, zo);
                extremes.min = extremes.min.cwiseMin(p);
                extremes.max = extremes.max.cwiseMax(p);
                ++occluded;
            }
        // A hand that hides nothing of the object (a rim pinched from the side, the fingers beside
        // the rim as the camera sees them): the true contacts are the surface its fingers touch.
        const bool touched = occluded == 0;
        if (touched)
            for (const Vector3d& p :
                 touchedSurfaceW(PosedHand(st.shape, st.grasp.final_pose), object, st.X_WO, 0.003)) {
                extremes.min = extremes.min.cwiseMin(p);
                extremes.max = extremes.max.cwiseMax(p);
            }
        const int robot_type = grasping::robotType(o.human_type);
        const grasping::TableOneResult table = grasping::tableOne(robot_type, extremes);
        const int k = o.object_only_frames;
        truth.update({
            {"human_type", o.human_type},
            {"robot_type", robot_type},
            {"approach_group", grasping::groupName(st.group)},
            // The approach direction as the hand moved: the chord of its wrist path.
            {"approach_direction_W", vec((st.end_W - st.start_W).normalized())},
            {"approach_end_frame", st.approach_end},
            {"hand_centroids_W", st.centroids},
            {"hand_object_distance_m", st.distances},
            {"closest_hand_point_W", st.closest},
            {"contact_points_W", {vec(table.c1), vec(table.c2)}},
            {"target_position_W", vec(table.target)},
            {"grasp_width_m", table.width_m},
            {"occluded_object_points", occluded},
            {"contacts_from", touched ? "touched surface" : "hidden surface"},
            {"occluded_extremes_W", {{"min", vec(extremes.min)}, {"max", vec(extremes.max)}}},
            {"final_hand_object_distance_m", st.final_distance},
            {"max_interpenetration_m", st.grasp.max_interpenetration_m},
            {"hand",
             {{"scale", st.shape.scale},
              {"left", st.shape.left},
              {"skin_rgb", {st.shape.skin.x(), st.shape.skin.y(), st.shape.skin.z()}}}},
            {"final_grasp_frames", {k + st.approach_frames + st.closing_frames, o.frames - 1}},
        });
    } else {
        truth["hand"] = nullptr;
    }
    st.writer->writeSideFile("truth.json", truth.dump(2) + "\n");
    st.writer->commit();
    return truth;
}

nlohmann::json generateDemonstration(const DemoOptions& options, const fs::path& out,
                                     const rgbd::ProgressFn& progress) {
    DemonstrationJob job(options, out);
    while (!job.done()) {
        job.step();
        if (progress && !progress(job.framesDone(), job.frameCount()))
            return {};  // the writer removes its partial folder
    }
    return job.finish();
}

}  // namespace grasp::synth
