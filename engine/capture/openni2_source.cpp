// An Xtion or a Kinect through OpenNI2, or an .oni file through the same path (OpenNI2's OniFile
// driver): colour (RGB888) and depth in millimetres registered to it (IMAGE_REGISTRATION_DEPTH_TO_COLOR,
// frames synchronised), the intrinsics from the colour stream's field of view.
#include <cmath>
#include <filesystem>
#include <string>

#include <dlfcn.h>
#include <OpenNI.h>
#include <opencv2/imgproc.hpp>

#include "capture/frame_source.h"
#include "core/errors.h"

namespace fs = std::filesystem;

namespace grasp::capture {

namespace {

// OpenNI2 has no call that lists its drivers: they are the libraries in OpenNI2/Drivers beside
// libOpenNI2 (its OpenNI.ini's default repository).
std::string driversFound() {
    Dl_info where{};
    if (!::dladdr(reinterpret_cast<void*>(&oniInitialize), &where) || !where.dli_fname) return "unknown drivers";
    const fs::path dir = fs::path(where.dli_fname).parent_path() / "OpenNI2" / "Drivers";
    std::string names;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        const std::string file = e.path().filename().string();
        if (file.rfind("lib", 0) != 0 || e.path().extension() != ".so") continue;
        names += (names.empty() ? "" : ", ") + file.substr(3, file.size() - 6);
    }
    return names.empty() ? "no drivers in " + dir.string() : "drivers " + names + " in " + dir.string();
}

class OpenNi2Source : public FrameSource {
public:
    OpenNi2Source(const std::string& uri, bool paced) {
        if (openni::OpenNI::initialize() != openni::STATUS_OK)
            throw UnavailableError(std::string("openni2: OpenNI2 does not start: ") +
                                   openni::OpenNI::getExtendedError());
        const bool file = !uri.empty() && fs::exists(uri);
        if (!uri.empty() && !file && uri.find("://") == std::string::npos && uri.find('@') == std::string::npos)
            throw InputError(uri + ": no such .oni file");
        if (!file) {
            openni::Array<openni::DeviceInfo> devices;
            openni::OpenNI::enumerateDevices(&devices);
            if (devices.getSize() == 0)
                throw UnavailableError("openni2: no device found (OpenNI2 loaded " + driversFound() + ")");
        }
        if (device_.open(uri.empty() ? openni::ANY_DEVICE : uri.c_str()) != openni::STATUS_OK)
            throw UnavailableError("openni2: cannot open " + (uri.empty() ? std::string("a device") : uri) + ": " +
                                   openni::OpenNI::getExtendedError());
        if (file) {
            if (openni::PlaybackControl* playback = device_.getPlaybackControl()) {
                playback->setRepeatEnabled(false);
                playback->setSpeed(paced ? 1.0f : -1.0f);  // -1: as fast as it reads
            }
        }
        if (depth_.create(device_, openni::SENSOR_DEPTH) != openni::STATUS_OK ||
            color_.create(device_, openni::SENSOR_COLOR) != openni::STATUS_OK)
            throw UnavailableError("openni2: " + (uri.empty() ? std::string("the device") : uri) +
                                   " has no depth and colour streams: " + openni::OpenNI::getExtendedError());
        if (!file) {
            openni::VideoMode mode = depth_.getVideoMode();
            mode.setPixelFormat(openni::PIXEL_FORMAT_DEPTH_1_MM);
            depth_.setVideoMode(mode);
            if (device_.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR))
                device_.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR);
            device_.setDepthColorSyncEnabled(true);
        }
        if (depth_.start() != openni::STATUS_OK || color_.start() != openni::STATUS_OK)
            throw UnavailableError(std::string("openni2: the streams do not start: ") +
                                   openni::OpenNI::getExtendedError());
        const openni::VideoMode c = color_.getVideoMode();
        rgbd::RecordingInfo& info = info_.recording;
        info.intrinsics.width = c.getResolutionX();
        info.intrinsics.height = c.getResolutionY();
        info.intrinsics.fx = info.intrinsics.width / (2.0 * std::tan(color_.getHorizontalFieldOfView() / 2.0));
        info.intrinsics.fy = info.intrinsics.height / (2.0 * std::tan(color_.getVerticalFieldOfView() / 2.0));
        info.intrinsics.cx = (info.intrinsics.width - 1) / 2.0;
        info.intrinsics.cy = (info.intrinsics.height - 1) / 2.0;
        info.fps = c.getFps() > 0 ? c.getFps() : 30.0;
        info.camera_pose_known = false;
        info.source = "openni2:" + (uri.empty() ? std::string("device") : uri);
        if (file && device_.getPlaybackControl())
            info_.frame_count = device_.getPlaybackControl()->getNumberOfFrames(color_);
    }
    ~OpenNi2Source() override {
        depth_.stop();
        color_.stop();
        depth_.destroy();
        color_.destroy();
        device_.close();
    }
    const SourceInfo& info() const override { return info_; }
    SourceStats stats() const override { return stats_; }

    std::optional<TimedFrame> next() override {
        openni::VideoFrameRef depth, color;
        // A file ends when no frame comes within a second; a device waits as long.
        if (!read(depth_, depth) || !read(color_, color)) return std::nullopt;
        if (depth.getWidth() != color.getWidth() || depth.getHeight() != color.getHeight())
            throw InputError("openni2: depth " + std::to_string(depth.getWidth()) + "x" +
                             std::to_string(depth.getHeight()) + " and colour " + std::to_string(color.getWidth()) +
                             "x" + std::to_string(color.getHeight()) + " differ: the depth is not registered");
        TimedFrame f;
        f.frame.index = stats_.delivered;
        const cv::Mat rgb(color.getHeight(), color.getWidth(), CV_8UC3, const_cast<void*>(color.getData()),
                          static_cast<size_t>(color.getStrideInBytes()));
        cv::cvtColor(rgb, f.frame.color, cv::COLOR_RGB2BGR);
        f.frame.depth_mm = cv::Mat(depth.getHeight(), depth.getWidth(), CV_16UC1, const_cast<void*>(depth.getData()),
                                   static_cast<size_t>(depth.getStrideInBytes()))
                               .clone();
        f.time_s = color.getTimestamp() * 1e-6;  // microseconds
        ++stats_.delivered;
        return f;
    }

private:
    static bool read(openni::VideoStream& stream, openni::VideoFrameRef& frame) {
        openni::VideoStream* streams[] = {&stream};
        int ready = -1;
        if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, 1000) != openni::STATUS_OK) return false;
        return stream.readFrame(&frame) == openni::STATUS_OK;
    }

    openni::Device device_;
    openni::VideoStream depth_, color_;
    SourceInfo info_;
    SourceStats stats_;
};

}  // namespace

std::unique_ptr<FrameSource> openOpenNi2(const std::string& uri, bool paced) {
    return std::make_unique<OpenNi2Source>(uri, paced);
}

}  // namespace grasp::capture
