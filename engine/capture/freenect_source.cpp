// A Kinect v1 through libfreenect: RGB and depth in millimetres registered to it
// (FREENECT_DEPTH_REGISTERED), at 640x480 and 30 fps. Under libfreenect's own playback library
// (fakenect: FAKENECT_PATH names a dump, its libfreenect.so comes first on LD_LIBRARY_PATH) only
// raw 11-bit depth exists; it is converted with libfreenect's formula (kinect_depth.h) and is not
// registered to the colour. A frame is the next depth and the next video image; where one stream
// delivers a second image before the other delivers one, the older is counted unpaired. Only the
// calls fakenect also provides are used.
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <optional>

#include <libfreenect.h>
#include <opencv2/imgproc.hpp>

#include "capture/frame_source.h"
#include "capture/kinect_depth.h"
#include "core/errors.h"

namespace grasp::capture {

namespace {

constexpr int kWidth = 640, kHeight = 480;

class FreenectSource : public FrameSource {
public:
    explicit FreenectSource(int device_index) : playback_(std::getenv("FAKENECT_PATH") != nullptr) {
        if (freenect_init(&context_, nullptr) < 0) throw UnavailableError("freenect: libfreenect does not start");
        freenect_set_log_level(context_, FREENECT_LOG_ERROR);
        freenect_select_subdevices(context_, FREENECT_DEVICE_CAMERA);
        const int devices = freenect_num_devices(context_);
        if (devices <= device_index || freenect_open_device(context_, &device_, device_index) < 0) {
            freenect_shutdown(context_);
            throw UnavailableError("freenect: no Kinect " + std::to_string(device_index) + " (libfreenect sees " +
                                   std::to_string(devices) +
                                   "); is it plugged in with its power supply, and may this user open it (the "
                                   "plugdev group)?");
        }
        freenect_set_user(device_, this);
        const freenect_frame_mode depth = freenect_find_depth_mode(
            FREENECT_RESOLUTION_MEDIUM, playback_ ? FREENECT_DEPTH_11BIT : FREENECT_DEPTH_REGISTERED);
        freenect_set_depth_mode(device_, depth);
        freenect_set_video_mode(device_, freenect_find_video_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_VIDEO_RGB));
        freenect_set_depth_callback(device_, [](freenect_device* d, void* data, std::uint32_t) {
            static_cast<FreenectSource*>(freenect_get_user(d))->onDepth(static_cast<const std::uint16_t*>(data));
        });
        freenect_set_video_callback(device_, [](freenect_device* d, void* data, std::uint32_t) {
            static_cast<FreenectSource*>(freenect_get_user(d))->onVideo(static_cast<const std::uint8_t*>(data));
        });
        if (freenect_start_depth(device_) < 0 || freenect_start_video(device_) < 0) {
            close();
            throw UnavailableError("freenect: the Kinect's depth and video streams do not start");
        }
        rgbd::RecordingInfo& info = info_.recording;
        info.intrinsics = rgbd::PinholeIntrinsics::kinectV1();
        info.fps = 30.0;
        info.camera_pose_known = false;
        info.source = playback_ ? std::string("freenect:fakenect:") + std::getenv("FAKENECT_PATH") : "freenect";
        start_ = std::chrono::steady_clock::now();
    }
    ~FreenectSource() override { close(); }
    const SourceInfo& info() const override { return info_; }
    SourceStats stats() const override { return stats_; }

    std::optional<TimedFrame> next() override {
        while (!(depth_ && video_)) {
            // fakenect returns -1 after the last line of its dump: the end of the stream.
            if (ended_ || freenect_process_events(context_) < 0) {
                ended_ = true;
                stats_.unpaired += (depth_ ? 1 : 0) + (video_ ? 1 : 0);
                depth_.reset();
                video_.reset();
                return std::nullopt;
            }
        }
        TimedFrame f;
        f.frame.index = stats_.delivered;
        f.frame.color = std::move(*video_);
        f.frame.depth_mm = std::move(*depth_);
        f.time_s = video_time_s_;
        depth_.reset();
        video_.reset();
        ++stats_.delivered;
        return f;
    }

private:
    double now() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

    void onDepth(const std::uint16_t* data) {
        if (depth_) ++stats_.unpaired;  // a second depth image before a video image
        // Copied first: libfreenect's buffer need not be 2-byte aligned (UBSan found it so in playback).
        cv::Mat mm(kHeight, kWidth, CV_16UC1);
        std::memcpy(mm.data, data, sizeof(std::uint16_t) * kWidth * kHeight);
        for (std::uint16_t& d : cv::Mat_<std::uint16_t>(mm))
            d = playback_ ? kinectRawToMm(d) : (d == FREENECT_DEPTH_MM_NO_VALUE ? 0 : d);
        depth_ = std::move(mm);
    }

    void onVideo(const std::uint8_t* rgb) {
        if (video_) ++stats_.unpaired;
        // libfreenect reuses the buffer after the callback: the conversion is the copy.
        cv::Mat bgr;
        cv::cvtColor(cv::Mat(kHeight, kWidth, CV_8UC3, const_cast<std::uint8_t*>(rgb)), bgr, cv::COLOR_RGB2BGR);
        video_ = std::move(bgr);
        video_time_s_ = now();
    }

    void close() {
        if (device_) {
            freenect_stop_depth(device_);
            freenect_stop_video(device_);
            freenect_close_device(device_);
            device_ = nullptr;
        }
        if (context_) {
            freenect_shutdown(context_);
            context_ = nullptr;
        }
    }

    bool playback_;
    freenect_context* context_ = nullptr;
    freenect_device* device_ = nullptr;
    std::optional<cv::Mat> depth_, video_;
    double video_time_s_ = 0.0;
    bool ended_ = false;
    std::chrono::steady_clock::time_point start_;
    SourceInfo info_;
    SourceStats stats_;
};

}  // namespace

std::unique_ptr<FrameSource> openFreenect(int device_index) { return std::make_unique<FreenectSource>(device_index); }

}  // namespace grasp::capture
