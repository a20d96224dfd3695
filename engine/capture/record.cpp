#include "capture/record.h"

#include <cmath>

#include "core/errors.h"
#include "core/format.h"
#include "perception/scene_model.h"

namespace grasp::capture {

RecordReport recordFromSource(FrameSource& source, const std::filesystem::path& out, const RecordOptions& options,
                              const rgbd::ProgressFn& progress) {
    RecordReport report;
    report.info = source.info().recording;
    if (options.X_WC) {  // given by the operator: it wins over what the source says
        report.info.X_WC = *options.X_WC;
        report.info.camera_pose_known = true;
    } else if (report.info.camera_pose_known) {
        report.camera_pose_from = source.info().camera_pose_from;
    }
    const int expected = options.max_frames > 0 && source.info().frame_count > 0
                             ? std::min(options.max_frames, source.info().frame_count)
                             : std::max(options.max_frames, source.info().frame_count);
    rgbd::RecordingWriter writer(out, report.info);
    // The operator keeps the hand out for the first second: observe's reference comes from there.
    const perception::SceneModelOptions reference;
    perception::StillStartWatch watch(report.info, reference);
    const int watched = std::max(reference.reference_frames, static_cast<int>(std::ceil(report.info.fps)));
    report.reference_frames_needed = reference.reference_frames;
    double first_time = 0.0;
    while (options.max_frames < 0 || report.frames < options.max_frames) {
        std::optional<TimedFrame> f = source.next();
        if (!f) break;
        if (report.frames == 0) first_time = f->time_s;
        if (options.max_seconds >= 0 && f->time_s - first_time > options.max_seconds) break;
        f->frame.index = report.frames;
        if (report.frames < watched) {
            watch.add(f->frame);
            report.start_frames_watched = report.frames + 1;
        }
        writer.writeFrame(f->frame);
        ++report.frames;
        if (options.on_frame) options.on_frame(*f, source.stats(), writer.bytesWritten());
        report.source_seconds = f->time_s - first_time;
        if (progress && !progress(report.frames, std::max(expected, 0))) break;
    }
    report.stats = source.stats();
    report.still_start_frames = watch.stillFrames();
    report.start_end_frame = watch.endFrame();
    report.start_end_reason = watch.endReason();
    if (report.frames == 0) throw InputError(out.string() + ": the source gave no frame; nothing was written");
    report.recording = writer.commit();
    report.bytes = writer.bytesWritten();
    report.info.frame_count = report.frames;
    return report;
}

std::string stillStartAccount(const RecordReport& r) {
    const double fps = r.info.fps > 0 ? r.info.fps : 30.0;
    const std::string span = "the first " + std::to_string(r.still_start_frames) + " frames (" +
                             formatFigure(r.still_start_frames / fps, "%.2f") + " s)";
    const std::string hand = r.info.camera_pose_known ? " and no hand" : " (the hand not checked: X_WC not known)";
    if (r.start_end_frame < 0 && r.still_start_frames < r.reference_frames_needed)
        return "warning: the recording has only " + std::to_string(r.still_start_frames) +
               " frames, fewer than observe's " + std::to_string(r.reference_frames_needed) + " reference frames";
    if (r.start_end_frame < 0)
        return "reference: " + span + " are still" + hand + "; observe takes its reference from them";
    const std::string why = " (frame " + std::to_string(r.start_end_frame) + ": " + r.start_end_reason + ")";
    if (r.still_start_frames >= r.reference_frames_needed)
        return "note: only " + span + " are still" + why + "; enough for observe's " +
               std::to_string(r.reference_frames_needed) +
               "-frame reference, but keep the hand out for the whole first second";
    return "warning: only " + span + " are still" + why + ", fewer than observe's " +
           std::to_string(r.reference_frames_needed) +
           " reference frames: observe will look for a later still stretch (or needs --reference); record again "
           "with the hand out of view for the first second";
}

}  // namespace grasp::capture
