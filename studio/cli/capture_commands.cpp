// import and record: recordings made elsewhere, and streams from a source, written as our folders;
// publish: a recording as the camera topics; calibrate: a recording's camera pose from a board.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "capture/frame_source.h"
#include "capture/record.h"
#include "capture/ros_publish.h"
#include "cli/commands.h"
#include "core/errors.h"
#include "core/format.h"
#include "perception/camera_calibration.h"

namespace fs = std::filesystem;

namespace grasp::cli {
namespace {

struct CaptureArgs {
    std::string source, out, intrinsics, camera_pose, camera_mount, topics;
    double fps = 30.0;              ///< record --source ros: the sensor's rate
    double rate = 1.0;              ///< publish: playback speed
    double wait_subscribers_s = 0;  ///< publish: wait this long for subscribers
    int repeat = 1;                 ///< publish: plays the recording this many times
    int frames = -1;
    double seconds = -1.0;
    bool force = false;
    std::string board;      ///< calibrate: the board file
    int first_frame = 0;    ///< calibrate: the first of the board's frames
    bool no_depth = false;  ///< calibrate: the corners alone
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

robot::CameraMount cameraMount(const CaptureArgs& a) {
    return a.camera_mount.empty() ? robot::CameraMount{} : robot::parseCameraMount(a.camera_mount, "--camera-mount");
}

void printReport(const capture::RecordReport& r) {
    const auto& k = r.info.intrinsics;
    const std::string pose = !r.info.camera_pose_known
                                 ? "; the camera's pose in W is not known yet (see docs/capture.md)"
                             : r.camera_pose_from.empty() ? ""
                                                          : "; X_WC from " + r.camera_pose_from;
    std::printf("%s: %d frames, %dx%d at %s fps, %s; %d dropped, %d unpaired; %s MB%s\n", r.recording.string().c_str(),
                r.frames, k.width, k.height, formatFigure(r.info.fps, "%.2f").c_str(), r.info.source.c_str(),
                r.stats.dropped, r.stats.unpaired, formatFigure(r.bytes / 1e6, "%.1f").c_str(), pose.c_str());
    message(capture::stillStartAccount(r));
    if (r.stats.head_moved_deg > 0.1)
        message("warning: the camera turned " + formatFigure(r.stats.head_moved_deg, "%.1f") +
                " deg on HIRO's neck during the recording; it keeps the pose of the start (hold the head still)");
}

int runPublish(const CaptureArgs& a) {
    capture::PublishOptions options;
    if (!a.topics.empty()) options.topics = capture::parseRosTopics(a.topics, "--topics");
    options.rate = a.rate;
    options.wait_for_subscribers_s = a.wait_subscribers_s;
    options.repeat = a.repeat;
    options.mount = cameraMount(a);
    const rgbd::RecordingReader recording(a.source);
    const capture::PublishReport r = capture::publishRecording(recording, options, progressLine("publishing"));
    endProgressLine();
    std::printf("%s: %d frames published on %s (%s, %s, %s) to %d subscriber%s; %s\n", a.source.c_str(), r.frames,
                r.master_uri.c_str(), options.topics.color.c_str(), options.topics.depth.c_str(),
                options.topics.info.c_str(), r.subscribers, r.subscribers == 1 ? "" : "s", r.head.c_str());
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
        if (!a.camera_mount.empty()) throw InputError("--camera-mount is for --source ros");
        return capture::openFrameSource(a.source, {}, true);
    }
    capture::RosSourceOptions ros;
    if (!a.topics.empty()) ros.topics = capture::parseRosTopics(a.topics, "--topics");
    ros.fps = a.fps;
    ros.mount = cameraMount(a);
    return capture::openRosSource(ros);
}

int runRecord(const CaptureArgs& a) {
    refuseToReplace(a);
    const std::unique_ptr<capture::FrameSource> source = liveSource(a);
    message("recording from " + a.source + ": keep the hand out of view for the first second (the scene observe "
            "finds the hand against), then demonstrate");
    const capture::RecordReport r = capture::recordFromSource(*source, a.out, recordOptions(a),
                                                              progressLine("recording"));
    endProgressLine();
    printReport(r);
    return 0;
}

int runCalibrate(const CaptureArgs& a) {
    const perception::CalibrationBoard board = perception::loadCalibrationBoard(a.board);
    const rgbd::RecordingReader recording(a.source);
    perception::CalibrationOptions options;
    options.first_frame = a.first_frame;
    if (a.frames > 0) options.max_frames = a.frames;
    options.depth_refinement = !a.no_depth;
    const perception::CameraCalibration c = perception::calibrateCamera(recording, board, options);
    perception::writeCalibration(recording.path(), c, a.board, options.depth_refinement);
    auto ids = [](const std::vector<int>& v) {
        std::string s;
        for (int id : v) s += (s.empty() ? "" : ", ") + std::to_string(id);
        return s;
    };
    const Eigen::Vector3d p = c.X_WC.translation();
    std::printf(
        "%s: X_WC from board '%s': camera at (%s, %s, %s) m; markers %s of %zu seen in %d frames%s; "
        "corners %s px RMS\n",
        a.source.c_str(), board.name.c_str(), formatFigure(p.x(), "%.4f").c_str(), formatFigure(p.y(), "%.4f").c_str(),
        formatFigure(p.z(), "%.4f").c_str(), ids(c.markers_used).c_str(), board.markers.size(), c.frames_used,
        (std::string(c.markers_missing.empty() ? "" : " (not seen: " + ids(c.markers_missing) + ")") +
         (c.markers_rejected.empty() ? "" : " (left out, their corners disagree: " + ids(c.markers_rejected) + ")"))
            .c_str(),
        formatFigure(c.reprojection_px, "%.2f").c_str());
    if (c.depth_points > 0)
        std::printf(
            "  depth: %d points on the markers' planes, %s mm RMS; it moved the corners' pose %s mm and %s deg\n",
            c.depth_points, formatFigure(c.plane_rms_mm, "%.1f").c_str(),
            formatFigure(c.depth_shift_mm, "%.1f").c_str(), formatFigure(c.depth_turn_deg, "%.2f").c_str());
    std::printf("  written into %s (and calibration.json beside it)\n",
                (recording.path() / "recording.json").string().c_str());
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
    record->add_option("--topics", r->topics,
                       "ros: COLOR,DEPTH,INFO[,JOINTS] topic names (empty keeps the default; JOINTS is "
                       "/joint_states, HIRO's neck for X_WC)");
    record->add_option("--camera-mount", r->camera_mount,
                       "ros: the camera on HIRO's head, x,y,z[,roll,pitch,yaw] in HEAD_JOINT1_Link (metres, "
                       "degrees; default 0.08,0,0.16)");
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
        "depth, camera_info) and HIRO's neck on /joint_states, so the chain can be tried without the robot");
    publish->add_option("REC", p->source, "recording folder")->required();
    publish->add_option("--topics", p->topics, "COLOR,DEPTH,INFO[,JOINTS] topic names (empty keeps the default)");
    publish->add_option("--camera-mount", p->camera_mount,
                        "the camera on HIRO's head for /joint_states, x,y,z[,roll,pitch,yaw] (default 0.08,0,0.16)");
    publish->add_option("--rate", p->rate, "playback speed (default 1: the recording's frame rate)")
        ->check(CLI::PositiveNumber);
    publish->add_option("--repeat", p->repeat, "play it N times, the stamps running on (default 1)")
        ->check(CLI::PositiveNumber);
    publish
        ->add_option("--wait-for-subscribers", p->wait_subscribers_s,
                     "wait up to S seconds for a subscriber on each topic before the first frame")
        ->check(CLI::NonNegativeNumber);

    auto c = std::make_shared<CaptureArgs>();
    auto* calibrate = app.add_subcommand(
        "calibrate",
        "the camera's pose in W (X_WC) from a board of ArUco markers at known poses, seen in the recording's "
        "first frames and refined by the depth on the markers; written into its recording.json");
    calibrate->add_option("REC", c->source, "recording folder")->required();
    calibrate->add_option("--board", c->board, "board file (grasp-studio-board: each marker's id, size and X_WM)")
        ->required();
    calibrate->add_option("--first", c->first_frame, "the first frame that shows the board (default 0)")
        ->check(CLI::NonNegativeNumber);
    calibrate->add_option("--frames", c->frames, "how many frames from --first to use (default 10)")
        ->check(CLI::PositiveNumber);
    calibrate->add_flag("--no-depth", c->no_depth, "the markers' corners alone, without the depth on them");
    return {[=] { return import->parsed() || record->parsed() || publish->parsed() || calibrate->parsed(); },
            [=] {
                return import->parsed()    ? runImport(*a)
                       : record->parsed()  ? runRecord(*r)
                       : publish->parsed() ? runPublish(*p)
                                           : runCalibrate(*c);
            }};
}

}  // namespace grasp::cli
