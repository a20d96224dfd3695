// import and record: recordings made elsewhere, and streams from a source, written as our folders.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "capture/frame_source.h"
#include "capture/record.h"
#include "capture/ros_publish.h"
#include "cli/commands.h"
#include "core/errors.h"
#include "core/format.h"

namespace fs = std::filesystem;

namespace grasp::cli {
namespace {

struct CaptureArgs {
    std::string source, out, intrinsics, camera_pose, topics;
    double fps = 30.0;              ///< record --source ros: the sensor's rate
    double rate = 1.0;              ///< publish: playback speed
    double wait_subscribers_s = 0;  ///< publish: wait this long for subscribers
    int repeat = 1;                 ///< publish: plays the recording this many times
    int frames = -1;
    double seconds = -1.0;
    bool force = false;
};

capture::RecordOptions recordOptions(const CaptureArgs& a) {
    capture::RecordOptions options;
    options.max_frames = a.frames;
    options.max_seconds = a.seconds;
    if (!a.camera_pose.empty()) options.X_WC = capture::parseCameraPose(a.camera_pose, "--camera-pose");
    return options;
}

void refuseToReplace(const CaptureArgs& a) {
    if (fs::exists(a.out) && !a.force)
        throw InputError(a.out +
                         ": exists; give --force to replace it (it is replaced only once the new one is whole)");
}

void printReport(const capture::RecordReport& r) {
    const auto& k = r.info.intrinsics;
    std::printf("%s: %d frames, %dx%d at %s fps, %s; %d dropped, %d unpaired%s\n", r.recording.string().c_str(),
                r.frames, k.width, k.height, formatFigure(r.info.fps, "%.2f").c_str(), r.info.source.c_str(),
                r.stats.dropped, r.stats.unpaired,
                r.info.camera_pose_known ? "" : "; the camera's pose in W is not known yet (see docs/capture.md)");
}

int runPublish(const CaptureArgs& a) {
    capture::PublishOptions options;
    if (!a.topics.empty()) options.topics = capture::parseRosTopics(a.topics, "--topics");
    options.rate = a.rate;
    options.wait_for_subscribers_s = a.wait_subscribers_s;
    options.repeat = a.repeat;
    const rgbd::RecordingReader recording(a.source);
    const capture::PublishReport r = capture::publishRecording(recording, options, progressLine("publishing"));
    endProgressLine();
    std::printf("%s: %d frames published on %s (%s, %s, %s) to %d subscriber%s\n", a.source.c_str(), r.frames,
                r.master_uri.c_str(), options.topics.color.c_str(), options.topics.depth.c_str(),
                options.topics.info.c_str(), r.subscribers, r.subscribers == 1 ? "" : "s");
    return 0;
}

int runImport(const CaptureArgs& a) {
    refuseToReplace(a);
    const capture::GivenIntrinsics k = a.intrinsics.empty() ? capture::GivenIntrinsics{}
                                                            : capture::parseIntrinsics(a.intrinsics, "--intrinsics");
    const bool bag = fs::is_regular_file(a.source) && fs::path(a.source).extension() == ".bag";
    if (!a.topics.empty() && !bag) throw InputError("--topics is for a ROS bag");
    const std::unique_ptr<capture::FrameSource> source = bag ? capture::openBag(
                                                                   a.source,
                                                                   capture::parseBagTopics(a.topics, "--topics"), k)
                                                             : capture::openFrameSource(a.source, k, false);
    const capture::RecordReport r = capture::recordFromSource(*source, a.out, recordOptions(a),
                                                              progressLine("importing"));
    endProgressLine();
    printReport(r);
    return 0;
}

std::unique_ptr<capture::FrameSource> liveSource(const CaptureArgs& a) {
    if (a.source != "ros") {
        if (!a.topics.empty()) throw InputError("--topics is for --source ros");
        return capture::openFrameSource(a.source, {}, true);
    }
    capture::RosSourceOptions ros;
    if (!a.topics.empty()) ros.topics = capture::parseRosTopics(a.topics, "--topics");
    ros.fps = a.fps;
    return capture::openRosSource(ros);
}

int runRecord(const CaptureArgs& a) {
    refuseToReplace(a);
    const std::unique_ptr<capture::FrameSource> source = liveSource(a);
    const capture::RecordReport r = capture::recordFromSource(*source, a.out, recordOptions(a),
                                                              progressLine("recording"));
    endProgressLine();
    printReport(r);
    return 0;
}

}  // namespace

CommandFamily addCaptureCommands(CLI::App& app) {
    auto a = std::make_shared<CaptureArgs>();
    auto* import = app.add_subcommand(
        "import",
        "a recording made elsewhere as one of ours: a ROS bag, a TUM RGB-D folder (rgb.txt, depth.txt), a "
        "folder of organised PCD clouds, or one of our recordings; nothing appears under --out until it is whole");
    import->add_option("SRC", a->source, "bag file or folder to import (or tum:DIR, pcd:DIR, replay:REC)")->required();
    import->add_option("--topics", a->topics,
                       "bag: COLOR,DEPTH,INFO topics (an empty one is found: depth has 'depth' in its name)");
    import->add_option("--out", a->out, "the new recording folder")->required();
    import->add_option("--intrinsics", a->intrinsics,
                       "fx,fy,cx,cy where the source has none (TUM default 525,525,319.5,239.5; PCD: fitted)");
    import->add_option("--camera-pose", a->camera_pose, "X_WC as x,y,z,qw,qx,qy,qz (default: not known)");
    import->add_option("--frames", a->frames, "only the first N frames")->check(CLI::PositiveNumber);
    import->add_flag("--force", a->force, "replace an existing recording at --out");

    auto r = std::make_shared<CaptureArgs>();
    auto* record = app.add_subcommand(
        "record", "a stream from a source written while it arrives; the frames the source lost are counted");
    record
        ->add_option("--source", r->source,
                     "ros (the openni_launch camera topics on $ROS_MASTER_URI) or replay:REC (one of our "
                     "recordings at its frame rate)")
        ->required();
    record->add_option("--topics", r->topics, "ros: COLOR,DEPTH,INFO topic names (empty keeps the default)");
    record->add_option("--fps", r->fps, "ros: the sensor's frame rate (default 30)")->check(CLI::PositiveNumber);
    record->add_option("--out", r->out, "the new recording folder")->required();
    auto* frames = record->add_option("--frames", r->frames, "stop after N frames")->check(CLI::PositiveNumber);
    auto* seconds = record->add_option("--seconds", r->seconds, "stop after S seconds")->check(CLI::PositiveNumber);
    frames->excludes(seconds);
    record->add_option("--camera-pose", r->camera_pose, "X_WC as x,y,z,qw,qx,qy,qz where the source has none");
    record->add_flag("--force", r->force, "replace an existing recording at --out");

    auto p = std::make_shared<CaptureArgs>();
    auto* publish = app.add_subcommand(
        "publish",
        "play a recording as the openni_launch camera topics on $ROS_MASTER_URI (rgb8 colour, 16UC1 registered "
        "depth, camera_info), so the chain can be tried without the robot");
    publish->add_option("REC", p->source, "recording folder")->required();
    publish->add_option("--topics", p->topics, "COLOR,DEPTH,INFO topic names (empty keeps the default)");
    publish->add_option("--rate", p->rate, "playback speed (default 1: the recording's frame rate)")
        ->check(CLI::PositiveNumber);
    publish->add_option("--repeat", p->repeat, "play it N times, the stamps running on (default 1)")
        ->check(CLI::PositiveNumber);
    publish
        ->add_option("--wait-for-subscribers", p->wait_subscribers_s,
                     "wait up to S seconds for a subscriber on each topic before the first frame")
        ->check(CLI::NonNegativeNumber);
    return {[=] { return import->parsed() || record->parsed() || publish->parsed(); },
            [=] { return import->parsed()   ? runImport(*a)
                         : record->parsed() ? runRecord(*r)
                                            : runPublish(*p); }};
}

}  // namespace grasp::cli
