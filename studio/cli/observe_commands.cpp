// observe (hand tracking, stages, contact candidates of one recording) and segment (table and
// objects of one PCD cloud); both run engine/perception's code.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "cli/commands.h"
#include "core/errors.h"
#include "core/json_fields.h"
#include "db/database.h"
#include "pipeline/observe_demonstration.h"
#include "perception/object_pose.h"
#include "perception/observer.h"
#include "perception/pcd_io.h"
#include "perception/segmentation.h"
#include "perception/skin.h"
#include "project/project.h"

namespace fs = std::filesystem;

namespace grasp::cli {
namespace {

struct Options {
    std::string recording, out, db, cloud, out_dir, project, method = "best";
    int reference = -1;
    int approach_end = -1;
    double contact_distance_m = 0.02;
    // object-pose
    std::string object;
    int first_frame = 0, pose_frames = 5;
    bool no_depth = false, no_upright = false;
};

int runObjectPose(const Options& a) {
    perception::ObjectPoseOptions options;
    options.first_frame = a.first_frame;
    options.max_frames = a.pose_frames;
    options.object = a.object;
    options.use_depth = !a.no_depth;
    if (a.no_upright) options.upright_tolerance_deg = 0;
    const auto pose = perception::findObjectPose(a.recording, options);
    if (!pose) {
        message(pose.reason());
        return 3;
    }
    const nlohmann::json j = perception::objectPoseToJson(*pose);
    if (!a.out.empty()) writeJsonFileAtomic(a.out, j);
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
}

int runObserve(const Options& a) {
    pipeline::DemonstrationOptions options;
    if (!a.project.empty()) options.observe.scene.work_area = project::Project::load(a.project).work_area;
    if (a.reference >= 0) options.observe.reference_frame = a.reference;
    if (a.approach_end >= 0) options.observe.approach_end_frame = a.approach_end;
    options.observe.contact_distance_m = a.contact_distance_m;
    if (a.method == "paper") options.recognition.recogniser = handpose::RecogniserOptions::paper();
    std::optional<handpose::Recogniser> recogniser;
    if (!a.db.empty()) {
        db::Database database = db::Database::open(a.db);
        recogniser.emplace(pipeline::buildRecogniser(database, options.recognition));
    }
    const rgbd::RecordingReader recording(a.recording, rgbd::FrameCaching::Keep);
    const pipeline::DemonstrationObservation d = pipeline::observeDemonstration(
        recording, options, recogniser ? &*recogniser : nullptr, progressLine("observing"));
    const perception::Observation& o = d.observation;
    if (!d.ok()) {
        message(o.message);
        return 3;
    }
    for (const pipeline::ObservationNote& note : d.notes) {
        if (note.kind == pipeline::ObservationNote::Kind::Warning)
            message("warning: " + note.text);
        else std::printf("%s: %s\n", a.recording.c_str(), note.text.c_str());
    }
    const fs::path out = a.out.empty() ? fs::path(a.recording) / "observation.json" : fs::path(a.out);
    writeJsonFileAtomic(out, pipeline::observationFileJson(d));
    std::printf(
        "%s: reference frame %d, hand in %zu frames, approach ends at frame %d, final grasp %d..%d, "
        "%d contact candidates in [%.3f %.3f %.3f]..[%.3f %.3f %.3f] m -> %s\n",
        a.recording.c_str(), o.reference_frame, o.track.size(), o.approach_end_frame, o.final_begin, o.final_end,
        o.contact_count, o.contact_min_W.x(), o.contact_min_W.y(), o.contact_min_W.z(), o.contact_max_W.x(),
        o.contact_max_W.y(), o.contact_max_W.z(), out.string().c_str());
    return 0;
}

int runSegment(const Options& a) {
    const perception::PcdCloud cloud = perception::readPcd(a.cloud);
    perception::SegmentOptions options;  // in the cloud's own frame (C): no crop, viewpoint = origin
    if (cloud.organized()) options.image_width = cloud.width;  // the table grown over neighbouring pixels
    const perception::SceneSegmentation s = perception::segmentScene(cloud.points, options, a.cloud);
    const perception::SkinRule skin;
    int skin_points = 0, finite = 0;
    for (size_t i = 0; i < cloud.points.size(); ++i) {
        if (!std::isfinite(cloud.points[i].z())) continue;
        ++finite;
        if (cloud.has_color) skin_points += skin(cloud.bgr[i][0], cloud.bgr[i][1], cloud.bgr[i][2]);
    }
    nlohmann::json objects = nlohmann::json::array();
    auto vec = [](const Eigen::Vector3d& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); };
    for (const auto& c : s.objects)
        objects.push_back({{"id", c.id},
                           {"label", perception::objectLabel(c.id)},
                           {"points", c.points},
                           {"min", vec(c.min)},
                           {"max", vec(c.max)},
                           {"centroid", vec(c.centroid)},
                           {"height_m", c.height_m}});
    nlohmann::json j = {
        {"format", "grasp-studio-segmentation"},
        {"version", 1},
        {"cloud", a.cloud},
        {"width", cloud.width},
        {"height", cloud.height},
        {"finite_points", finite},
        {"plane", {{"normal", vec(s.plane.normal)}, {"offset", s.plane.offset}, {"inliers", s.plane_inliers}}},
        {"objects", objects},
        {"skin_fraction", finite && cloud.has_color ? nlohmann::json(double(skin_points) / finite) : nlohmann::json()},
        {"labels", {{"other", perception::kLabelOther}, {"table", perception::kLabelTable}, {"object k", "1 + k"}}},
    };
    if (!a.out_dir.empty()) {
        fs::create_directories(a.out_dir);
        const fs::path labels = fs::path(a.out_dir) / (fs::path(a.cloud).stem().string() + ".labels.pcd");
        perception::writeLabelPcd(labels, cloud, s.labels);
        j["label_cloud"] = labels.string();
        writeJsonFileAtomic(fs::path(a.out_dir) / (fs::path(a.cloud).stem().string() + ".segmentation.json"), j);
    }
    std::printf("%s\n", j.dump(2).c_str());
    return 0;
}

}  // namespace

CommandFamily addObserveCommands(CLI::App& app) {
    auto a = std::make_shared<Options>();
    auto* observe = app.add_subcommand(
        "observe",
        "hand tracking, the approach stage and contact candidates of one recording; writes observation.json "
        "(exit 3: no hand seen / hand never reached the object)");
    observe->add_option("REC", a->recording, "recording folder")->required();
    observe->add_option("--db", a->db,
                        "hand-pose database: recognise the pre-grasp type (fills roi, hlac, recognition)");
    observe->add_option("--method", a->method, "recogniser: best (default) or paper (HLAC-25 r=1 1-NN)")
        ->check(CLI::IsMember({"paper", "best"}));
    observe->add_option("--out", a->out, "output file (default REC/observation.json)");
    observe->add_option("--reference", a->reference, "reference frame (object only); default: chosen automatically");
    observe->add_option("--approach-end", a->approach_end,
                        "the frame the approach ends on, as the operator sees it (a frame with the hand, no later than "
                        "the final grasp stage); default: where hand and object come within the contact distance");
    observe->add_option("--project", a->project, "project folder whose work area to use (default: the built-in box)");
    observe->add_option("--contact-distance", a->contact_distance_m, "approach end distance, metres (default 0.02)");
    auto* segment = app.add_subcommand(
        "segment",
        "support plane and objects of one PCD cloud; prints JSON, writes a per-point label cloud "
        "(0 other, 1 table, 1+k object k) with --out");
    segment->add_option("CLOUD", a->cloud, "PCD file")->required();
    segment->add_option("--out", a->out_dir, "folder for NAME.labels.pcd and NAME.segmentation.json");
    auto* pose = app.add_subcommand(
        "object-pose",
        "the object's pose X_WO from its ArUco marker in a recording's hand-free frames; prints JSON "
        "(exit 3: no known marker seen)");
    pose->add_option("REC", a->recording, "recording folder")->required();
    pose->add_option("--object", a->object, "only this object's marker (default: the known marker seen most)");
    pose->add_option("--first-frame", a->first_frame, "first hand-free frame (default 0)")
        ->check(CLI::NonNegativeNumber);
    pose->add_option("--frames", a->pose_frames, "hand-free frames to combine (default 5)")->check(CLI::PositiveNumber);
    pose->add_flag("--no-depth", a->no_depth, "PnP only: no correction of distance and tilt from the depth");
    pose->add_flag("--no-upright", a->no_upright, "keep the measured tilt (do not stand the object upright)");
    pose->add_option("--out", a->out, "also write the JSON to this file");
    return {[=] { return observe->parsed() || segment->parsed() || pose->parsed(); },
            [=] { return observe->parsed() ? runObserve(*a)
                         : pose->parsed()  ? runObjectPose(*a)
                                           : runSegment(*a); }};
}

}  // namespace grasp::cli
