#include "capture/record.h"

#include "core/errors.h"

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
    double first_time = 0.0;
    while (options.max_frames < 0 || report.frames < options.max_frames) {
        std::optional<TimedFrame> f = source.next();
        if (!f) break;
        if (report.frames == 0) first_time = f->time_s;
        if (options.max_seconds >= 0 && f->time_s - first_time > options.max_seconds) break;
        f->frame.index = report.frames;
        writer.writeFrame(f->frame);
        ++report.frames;
        if (options.on_frame) options.on_frame(*f, source.stats());
        report.source_seconds = f->time_s - first_time;
        if (progress && !progress(report.frames, std::max(expected, 0))) break;
    }
    report.stats = source.stats();
    if (report.frames == 0) throw InputError(out.string() + ": the source gave no frame; nothing was written");
    report.recording = writer.commit();
    report.info.frame_count = report.frames;
    return report;
}

}  // namespace grasp::capture
