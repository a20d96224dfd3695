#include "synth/demonstration.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <optional>
#include <random>

#include "core/errors.h"
#include "core/json_fields.h"
#include "geometry/triangle_mesh.h"
#include "grasp/grasp_types.h"
#include "grasp/table_one.h"
#include "render/renderer.h"

namespace fs = std::filesystem;

namespace grasp::synth {
namespace {

using Eigen::Vector3d;
using grasping::ApproachGroup;

double minimumJerk(double t) {
    t = std::clamp(t, 0.0, 1.0);
    return t * t * t * (10.0 - 15.0 * t + 6.0 * t * t);
}

// Real skin tones from very light to very dark (linear RGB); hues stay close, lightness varies.
const Eigen::Vector3f kSkinTones[] = {
    {0.96f, 0.80f, 0.69f}, {0.90f, 0.71f, 0.59f}, {0.80f, 0.58f, 0.45f},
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

// The fully closed angles the fingers move towards while grasping.
HandPose closedAngles(const HandPose& from) {
    HandPose closed = from;
    for (auto& f : closed.fingers) {
        f.mcp = 1.35;
        f.pip = 1.55;
        f.dip = 0.95;
    }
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
            labels.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(std::lround(flat_bgr.at<cv::Vec3b>(v, u)[2] / 50.0));
    return labels;
}

enum Label : std::uint8_t { kNothing = 0, kTable = 1, kObject = 2, kSkin = 3, kSleeve = 4 };
Eigen::Vector3f labelColor(Label l) { return {l * 50.0f / 255.0f, 0.0f, 0.0f}; }

nlohmann::json vec(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

Eigen::Vector3d forearmDirection(int human_type) {
    const ApproachGroup group = grasping::approachGroup(human_type);
    // From above, the forearm rises almost straight up (leaning a little to the operator's side):
    // seen from the head camera it then hides the far side of the object, not its width.
    if (group == ApproachGroup::Z) return Vector3d(0.1, -0.25, 1.0).normalized();
    return (-grasping::approachDirectionW(group) + Vector3d(0.25, -0.8, 0.35)).normalized();
}

fs::path objectAssetsDir() {
    if (const char* env = std::getenv("GRASP_ASSETS"); env && *env) return fs::path(env) / "objects";
    return fs::path(GRASP_SOURCE_ASSETS_DIR) / "objects";
}

Eigen::Isometry3d objectPoseW(const Eigen::Vector3d& pose, const TableScene& scene) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Vector3d(pose.x(), pose.y(), scene.table_top_z);
    X.linear() = Eigen::AngleAxisd(pose.z() * M_PI / 180.0, Vector3d::UnitZ()).toRotationMatrix();
    return X;
}

Eigen::Matrix3d handOrientation(int human_type) {
    const ApproachGroup group = grasping::approachGroup(human_type);
    const Vector3d a = grasping::approachDirectionW(group);
    const Vector3d z_H = -a;  // the palm (-z_H) faces where the hand is going
    const Vector3d fingers_neutral = group == ApproachGroup::Z ? Vector3d::UnitX() : Vector3d::UnitZ();
    const int r = grasping::wristRotation(human_type);
    const double turn = r == 0 ? 0.0 : (r == 1 ? M_PI / 2 : -M_PI / 2);
    const Vector3d x_H = Eigen::AngleAxisd(turn, z_H) * fingers_neutral;
    Eigen::Matrix3d R;
    R.col(0) = x_H;
    R.col(1) = z_H.cross(x_H);
    R.col(2) = z_H;
    return R;
}

HandPose preGraspAngles(int human_type) {
    grasping::checkHumanType(human_type);
    HandPose h;
    // An open "C": the fingers curved, the thumb turned out to oppose them.
    const double spreads[4] = {0.14, 0.03, -0.07, -0.17};
    for (int i = 0; i < 4; ++i) h.fingers[i] = {spreads[i], 0.35, 0.45, 0.25};
    h.thumb = ThumbAngles{0.75, 0.15, 0.15, 0.20};
    return h;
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
    const Eigen::Matrix3d R = Eigen::AngleAxisd(15.0 * M_PI / 180.0 * variation * sym(rng), R_nominal.col(2)) * R_nominal;
    pose.X_WH.linear() = R;
    const Vector3d f = forearmDirection(human_type);
    const Vector3d jitter_axis = f.normalized().unitOrthogonal();
    pose.forearm_dir_W = Eigen::AngleAxisd(15.0 * M_PI / 180.0 * variation * sym(rng), jitter_axis) * f.normalized();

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
        auto pen_at = [&](double s) { return penetration(PosedHand(shape, blendAngles(final_pose, closed, s, chain)), object, X_OW, chain); };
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

namespace {

// The object alone on the table: a scene the grasp is carried to for reproduction.
nlohmann::json renderObjectScene(const DemoOptions& o, const ObjectModel& object, const fs::path& out,
                                 const rgbd::ProgressFn& progress) {
    rgbd::RecordingInfo info;
    info.fps = o.fps;
    info.intrinsics = rgbd::PinholeIntrinsics::kinectV1();
    info.X_WC = o.camera.X_WC();
    info.source = "virtual-kinect";
    render::CameraView view;
    view.intrinsics = info.intrinsics;
    view.X_WC = info.X_WC;
    render::Renderer renderer(info.intrinsics.width, info.intrinsics.height);
    Eigen::Isometry3d X_WTable = Eigen::Isometry3d::Identity();
    X_WTable.translation() = Vector3d(o.scene.table_center.x(), o.scene.table_center.y(),
                                      o.scene.table_top_z - 0.5 * o.scene.table_size.z());
    geometry::TriangleMesh table_mesh = geometry::makeBox(o.scene.table_size.cast<float>());
    table_mesh.colors.assign(table_mesh.vertices.size(), o.scene.table_color);
    const render::GpuMesh table_gpu(table_mesh);
    const render::GpuMesh object_gpu(geometry::loadMesh(objectAssetsDir() / (o.object + ".ply")));
    const render::GpuMesh marker_gpu(markerQuad(object.marker), markerTexture(object.marker));
    const Eigen::Isometry3d X_WO = objectPoseW(o.object_pose, o.scene);
    KinectNoiseOptions noise;
    noise.depth_noise = noise.color_noise = o.noise;
    NoiseRng sensor_rng(o.seed * 7919 + 17);
    rgbd::RecordingWriter writer(out, info);
    for (int i = 0; i < o.frames; ++i) {
        renderer.begin(view, o.scene.background);
        renderer.drawMesh(table_gpu, X_WTable);
        renderer.drawMesh(object_gpu, X_WO);
        renderer.drawMesh(marker_gpu, X_WO);
        renderer.finish();
        rgbd::RgbdFrame frame;
        frame.index = i;
        frame.color = renderer.readColor();
        kinectColor(frame.color, 1.0, noise, sensor_rng);
        frame.depth_mm = kinectDepth(renderer.readDepth(), info.intrinsics, noise, sensor_rng);
        writer.writeFrame(frame);
        if (progress && !progress(i + 1, o.frames)) return {};
    }
    nlohmann::json truth = {
        {"format", "grasp-studio-truth"}, {"version", 1}, {"object", o.object}, {"X_WO", poseToJson(X_WO)},
        {"marker", {{"dictionary", "DICT_4X4_50"}, {"id", object.marker.id}, {"size_m", object.marker.size_m},
                    {"X_OM", poseToJson(object.marker.X_OM)}}},
        {"seed", o.seed}, {"noise", o.noise}, {"hand", nullptr}};
    writer.writeSideFile("truth.json", truth.dump(2) + "\n");
    writer.commit();
    return truth;
}

}  // namespace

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

nlohmann::json generateDemonstration(const DemoOptions& o_in, const fs::path& out, const rgbd::ProgressFn& progress) {
    DemoOptions o = o_in;
    if (!o.with_hand) o.object_only_frames = o.frames;
    const ObjectModel object = makeObject(o.object);
    if (!o.with_hand && (o.frames < 1 || o.frames > 100000)) throw InputError("--frames must be at least 1");
    if (!o.with_hand) return renderObjectScene(o, object, out, progress);
    grasping::checkHumanType(o.human_type);
    if (o.frames < o.object_only_frames + 30 || o.frames > 100000)
        throw InputError("--frames must be at least " + std::to_string(o.object_only_frames + 30) + " (got " +
                         std::to_string(o.frames) + ")");
    if (o.variation < 0.0 || o.variation > 1.0) throw InputError("variation must be within 0..1");
    if (o.fps <= 0.0) throw InputError("fps must be positive");

    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> uniform(0.0, 1.0), sym(-1.0, 1.0);
    HandShape shape;
    shape.left = o.left_hand;
    shape.scale = 1.0 + 0.15 * o.variation * sym(rng);
    shape.skin = o.variation > 0 ? skinTone(uniform(rng)) : skinTone(0.3);
    const Eigen::Isometry3d X_WO = objectPoseW(o.object_pose, o.scene);
    const FinalGrasp grasp = planFinalGrasp(object, X_WO, o.human_type, shape, o.seed, o.variation);
    const grasping::ApproachGroup group = grasping::approachGroup(o.human_type);
    const Vector3d a = grasping::approachDirectionW(group);

    // The path: from D before the final wrist position, bowed sideways a little, with tremor.
    const Vector3d end_W = grasp.pre_shape.X_WH.translation();
    const double distance = group == ApproachGroup::Z ? 0.17 : 0.28;
    const Vector3d start_W = end_W - distance * a;
    const Vector3d bow_dir = group == ApproachGroup::Z ? Vector3d(-1, 0, 0) : Vector3d(0, 0, 1);
    const double bow = (0.01 + 0.02 * uniform(rng)) * (o.variation > 0 ? 1.0 : 0.5);
    const double tremor_m = 0.0015 * std::max(0.3, o.variation);
    const int k = o.object_only_frames;
    const int moving = o.frames - k;
    const int approach_frames = std::max(10, static_cast<int>(0.5 * moving));
    const int closing_frames = std::max(4, static_cast<int>(0.15 * moving));
    const std::vector<Vector3d> shake = tremor(o.frames, rng);
    const HandPose relaxed = relaxedAngles(grasp.pre_shape);

    // The renderer, the Kinect and the scene's fixed parts.
    rgbd::RecordingInfo info;
    info.fps = o.fps;
    info.intrinsics = rgbd::PinholeIntrinsics::kinectV1();
    info.X_WC = o.camera.X_WC();
    info.source = "virtual-kinect";
    render::CameraView view;
    view.intrinsics = info.intrinsics;
    view.X_WC = info.X_WC;
    view.near_m = 0.05;
    view.far_m = 10.0;
    render::Renderer renderer(info.intrinsics.width, info.intrinsics.height);
    Eigen::Isometry3d X_WTable = Eigen::Isometry3d::Identity();
    X_WTable.translation() = Vector3d(o.scene.table_center.x(), o.scene.table_center.y(),
                                      o.scene.table_top_z - 0.5 * o.scene.table_size.z());
    geometry::TriangleMesh table_mesh = geometry::makeBox(o.scene.table_size.cast<float>());
    table_mesh.colors.assign(table_mesh.vertices.size(), o.scene.table_color);
    const render::GpuMesh table_gpu(table_mesh);
    const fs::path mesh_file = objectAssetsDir() / (o.object + ".ply");
    const render::GpuMesh object_gpu(geometry::loadMesh(mesh_file));  // like any user mesh, through assimp
    const render::GpuMesh marker_gpu(markerQuad(object.marker), markerTexture(object.marker));
    KinectNoiseOptions noise;
    noise.depth_noise = noise.color_noise = o.noise;
    const double lighting_gain = o.noise ? 0.92 + 0.16 * uniform(rng) : 1.0;
    NoiseRng sensor_rng(o.seed * 7919 + 17);

    nlohmann::json centroids = nlohmann::json::array();
    int approach_end = -1;
    rgbd::RecordingWriter writer(out, info);
    cv::Mat final_clean_depth;
    PosedHand final_hand(shape, grasp.final_pose);
    double worst_distance_at_rest = 1e9;
    for (int i = 0; i < o.frames; ++i) {
        std::optional<HandPose> pose;
        if (i >= k) {
            HandPose p = grasp.pre_shape;
            const int t = i - k;
            if (t < approach_frames) {
                const double s = minimumJerk(double(t) / (approach_frames - 1));
                const Vector3d along = start_W + s * (end_W - start_W);
                const double fade = 1.0 - double(t) / (approach_frames - 1);  // tremor settles on arrival
                p = blendAngles(relaxed, grasp.pre_shape, minimumJerk(s / 0.7));  // pre-shaped by 70 %
                p.X_WH.translation() = along + bow * std::sin(M_PI * s) * bow_dir + tremor_m * fade * shake[i];
            } else if (t < approach_frames + closing_frames) {
                const double c = minimumJerk(double(t - approach_frames + 1) / closing_frames);
                p = blendAngles(grasp.pre_shape, grasp.final_pose, c);
            } else {
                p = grasp.final_pose;
            }
            pose = p;
        }
        std::optional<PosedHand> hand;
        std::unique_ptr<render::GpuMesh> skin_gpu, sleeve_gpu;
        if (pose) {
            hand.emplace(shape, *pose);
            geometry::TriangleMesh skin = hand->skinMesh(), sleeve = hand->sleeveMesh();
            skin.colors.assign(skin.vertices.size(), shape.skin);
            sleeve.colors.assign(sleeve.vertices.size(), shape.sleeve);
            skin_gpu = std::make_unique<render::GpuMesh>(skin);
            sleeve_gpu = std::make_unique<render::GpuMesh>(sleeve);
        }
        // Colour and ideal depth.
        renderer.begin(view, o.scene.background);
        renderer.drawMesh(table_gpu, X_WTable);
        renderer.drawMesh(object_gpu, X_WO);
        renderer.drawMesh(marker_gpu, X_WO);
        if (hand) {
            renderer.drawMesh(*skin_gpu, Eigen::Isometry3d::Identity());
            renderer.drawMesh(*sleeve_gpu, Eigen::Isometry3d::Identity());
        }
        renderer.finish();
        rgbd::RgbdFrame frame;
        frame.index = i;
        frame.color = renderer.readColor();
        const cv::Mat clean_depth = renderer.readDepth();
        // Labels: which surface each pixel sees.
        renderer.begin(view, {0, 0, 0});
        renderer.drawMeshFlat(table_gpu, X_WTable, labelColor(kTable));
        renderer.drawMeshFlat(object_gpu, X_WO, labelColor(kObject));
        renderer.drawMeshFlat(marker_gpu, X_WO, labelColor(kObject));
        if (hand) {
            renderer.drawMeshFlat(*skin_gpu, Eigen::Isometry3d::Identity(), labelColor(kSkin));
            renderer.drawMeshFlat(*sleeve_gpu, Eigen::Isometry3d::Identity(), labelColor(kSleeve));
        }
        renderer.finish();
        const cv::Mat labels = labelImage(renderer.readColor());

        // Truth: the centroid of the visible skin surface, in W.
        Vector3d sum = Vector3d::Zero();
        int count = 0;
        for (int v = 0; v < labels.rows; ++v)
            for (int u = 0; u < labels.cols; ++u) {
                const float z = clean_depth.at<float>(v, u);
                if (labels.at<std::uint8_t>(v, u) != kSkin || z <= 0) continue;
                sum += info.X_WC * info.intrinsics.backProject(u, v, z);
                ++count;
            }
        if (count >= 20) {
            const Vector3d c = sum / count;
            centroids.push_back({i, c.x(), c.y(), c.z()});
        }
        // Truth: the approach ends at the first frame the hand comes within 2 cm of the object.
        if (hand && approach_end < 0) {
            const double distance_m = -penetration(*hand, object, X_WO.inverse(), -2, false);
            if (distance_m < 0.02) approach_end = i;
        }
        if (i == o.frames - 1) {
            final_clean_depth = clean_depth.clone();
            worst_distance_at_rest = -penetration(*hand, object, X_WO.inverse());
        }

        kinectColor(frame.color, lighting_gain, noise, sensor_rng);
        frame.depth_mm = kinectDepth(clean_depth, info.intrinsics, noise, sensor_rng);
        writer.writeFrame(frame);
        if (progress && !progress(i + 1, o.frames)) return {};  // the writer removes its partial folder
    }

    // Truth: the surface of the item (not its marker board) the hand hides from the camera in the
    // final grasp.
    renderer.begin(view, {0, 0, 0});
    renderer.drawMesh(render::GpuMesh(object.mesh(1.0, false)), X_WO);
    renderer.finish();
    const cv::Mat object_depth = renderer.readDepth();
    grasping::Extremes extremes{Vector3d::Constant(1e9), Vector3d::Constant(-1e9)};
    int occluded = 0;
    for (int v = 0; v < object_depth.rows; ++v)
        for (int u = 0; u < object_depth.cols; ++u) {
            const float zo = object_depth.at<float>(v, u), zs = final_clean_depth.at<float>(v, u);
            if (zo <= 0 || zs <= 0 || zs > zo - 0.003f) continue;
            const Vector3d p = info.X_WC * info.intrinsics.backProject(u, v, zo);
            extremes.min = extremes.min.cwiseMin(p);
            extremes.max = extremes.max.cwiseMax(p);
            ++occluded;
        }
    if (occluded == 0) throw InputError(o.object + " type " + std::to_string(o.human_type) +
                                        ": the hand hides no part of the object from the camera in its final grasp");
    const int robot_type = grasping::robotType(o.human_type);
    const grasping::TableOneResult table = grasping::tableOne(robot_type, extremes);
    // The approach direction as the hand moved: the chord of its wrist path over the approach.
    const Vector3d direction = (end_W - start_W).normalized();

    nlohmann::json truth = {
        {"format", "grasp-studio-truth"},
        {"version", 1},
        {"object", o.object},
        {"X_WO", poseToJson(X_WO)},
        {"human_type", o.human_type},
        {"robot_type", robot_type},
        {"approach_group", grasping::groupName(group)},
        {"approach_direction_W", vec(direction)},
        {"approach_end_frame", approach_end},
        {"hand_centroids_W", centroids},
        {"contact_points_W", {vec(table.c1), vec(table.c2)}},
        {"target_position_W", vec(table.target)},
        {"grasp_width_m", table.width_m},
        {"occluded_object_points", occluded},
        {"occluded_extremes_W", {{"min", vec(extremes.min)}, {"max", vec(extremes.max)}}},
        {"final_hand_object_distance_m", worst_distance_at_rest},
        {"max_interpenetration_m", grasp.max_interpenetration_m},
        {"marker", {{"dictionary", "DICT_4X4_50"}, {"id", object.marker.id}, {"size_m", object.marker.size_m},
                    {"X_OM", poseToJson(object.marker.X_OM)}}},
        {"hand", {{"scale", shape.scale}, {"left", shape.left},
                  {"skin_rgb", {shape.skin.x(), shape.skin.y(), shape.skin.z()}}}},
        {"object_only_frames", k},
        {"final_grasp_frames", {k + approach_frames + closing_frames, o.frames - 1}},
        {"seed", o.seed},
        {"noise", o.noise},
        {"variation", o.variation},
    };
    writer.writeSideFile("truth.json", truth.dump(2) + "\n");
    writer.commit();
    return truth;
}

}  // namespace grasp::synth
