#include "rgbd/recording.h"

#include <array>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/image_file.h"
#include "core/json_fields.h"

namespace fs = std::filesystem;

namespace grasp::rgbd {
namespace {

std::string frameFileName(int index) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.png", index);
    return name;
}

// Parses "NNNNNN.png" into its index; -1 for any other name.
int frameIndexOf(const std::string& name) {
    if (name.size() != 10 || name.substr(6) != ".png") return -1;
    int index = 0;
    for (int i = 0; i < 6; ++i) {
        if (name[i] < '0' || name[i] > '9') return -1;
        index = index * 10 + (name[i] - '0');
    }
    return index;
}

std::string typeName(const cv::Mat& m) {
    std::ostringstream s;
    const int depth = m.depth();
    const char* d = depth == CV_8U ? "8-bit" : depth == CV_16U ? "16-bit" : depth == CV_32F ? "float" : "other";
    s << d << " with " << m.channels() << " channel" << (m.channels() == 1 ? "" : "s");
    return s.str();
}

cv::Mat readPng(const fs::path& file, int expected_type, const PinholeIntrinsics& K) {
    if (!fs::exists(file)) throw InputError(file.string() + ": frame image is missing");
    cv::Mat img = readImageFile(file);
    if (img.cols != K.width || img.rows != K.height) {
        std::ostringstream msg;
        msg << file.string() << ": image is " << img.cols << "x" << img.rows << ", recording.json says " << K.width
            << "x" << K.height;
        throw InputError(msg.str());
    }
    if (img.type() != expected_type) {
        const char* want = expected_type == CV_16UC1 ? "16-bit single-channel depth (millimetres)"
                                                     : "8-bit 3-channel colour";
        throw InputError(file.string() + ": image is " + typeName(img) + ", expected " + want);
    }
    return img;
}

void checkFrameImage(const cv::Mat& img, int expected_type, const PinholeIntrinsics& K, const std::string& what,
                     int index) {
    if (img.cols != K.width || img.rows != K.height || img.type() != expected_type) {
        std::ostringstream msg;
        msg << "frame " << index << ": " << what << " image must be " << K.width << "x" << K.height
            << (expected_type == CV_16UC1 ? " 16-bit single-channel" : " 8-bit 3-channel") << ", got " << img.cols
            << "x" << img.rows << " " << typeName(img);
        throw InputError(msg.str());
    }
}

}  // namespace

fs::path framePath(const fs::path& recording, const std::string& kind, int index) {
    return recording / kind / frameFileName(index);
}

RecordingInfo readRecordingInfo(const fs::path& recording) {
    const fs::path file = recording / "recording.json";
    if (!fs::is_directory(recording)) throw InputError(recording.string() + ": not a recording folder");
    const nlohmann::json doc = readJsonFile(file);
    const JsonReader r(doc, file.string());
    r.expectFormat(kRecordingFormat, kRecordingVersion);

    RecordingInfo info;
    info.frame_count = r.integer("frame_count");
    if (info.frame_count < 1) r.fail("frame_count", "must be at least 1");
    info.fps = r.number("fps");
    if (info.fps <= 0) r.fail("fps", "must be positive");
    const JsonReader k = r.child("intrinsics");
    info.intrinsics.width = k.integer("width");
    info.intrinsics.height = k.integer("height");
    if (info.intrinsics.width < 1 || info.intrinsics.height < 1) k.fail("width", "and height must be positive");
    info.intrinsics.fx = k.number("fx");
    info.intrinsics.fy = k.number("fy");
    if (info.intrinsics.fx <= 0 || info.intrinsics.fy <= 0) k.fail("fx", "and fy must be positive");
    info.intrinsics.cx = k.number("cx");
    info.intrinsics.cy = k.number("cy");
    // The principal point lies in the image (a wrong one moves every back-projected point).
    if (info.intrinsics.cx < 0 || info.intrinsics.cx > info.intrinsics.width)
        k.fail("cx", "is outside the image's width " + std::to_string(info.intrinsics.width));
    if (info.intrinsics.cy < 0 || info.intrinsics.cy > info.intrinsics.height)
        k.fail("cy", "is outside the image's height " + std::to_string(info.intrinsics.height));
    info.depth_unit_m = r.number("depth_unit_m");
    if (std::abs(info.depth_unit_m - kDepthUnitM) > 1e-12) {
        std::ostringstream msg;
        msg << "is " << info.depth_unit_m << ", but depth PNGs of this format are millimetres (" << kDepthUnitM << ")";
        r.fail("depth_unit_m", msg.str());
    }
    info.camera_pose_known = !r.field("X_WC").is_null();
    if (info.camera_pose_known) info.X_WC = r.pose("X_WC");
    info.source = r.has("source") ? r.string("source") : "unknown";
    return info;
}

void requireCameraPose(const RecordingInfo& info, const fs::path& recording) {
    if (info.camera_pose_known) return;
    throw InputError((recording / "recording.json").string() +
                     ": the camera's pose in the world (X_WC) is not known, so nothing seen can be placed on the "
                     "table; give it when importing or recording (--camera-pose x,y,z,qw,qx,qy,qz), calibrate it "
                     "from a board in view (grasp-studio calibrate REC --board FILE), or write it into "
                     "recording.json's X_WC (docs/capture.md)");
}

struct RecordingReader::FrameCache {
    std::mutex mutex;
    std::vector<std::optional<RgbdFrame>> frames;
    std::size_t bytes = 0;  ///< of the frames kept, at most kKeptFrameBytes
};

RecordingReader::RecordingReader(fs::path recording, FrameCaching caching)
    : path_(std::move(recording)), info_(readRecordingInfo(path_)) {
    if (caching == FrameCaching::Keep) {
        cache_ = std::make_shared<FrameCache>();
        cache_->frames.resize(static_cast<size_t>(info_.frame_count));
    }
}

RgbdFrame RecordingReader::readFrame(int index) const {
    if (index < 0 || index >= info_.frame_count) {
        throw InputError(path_.string() + ": frame " + std::to_string(index) + " is outside 0.." +
                         std::to_string(info_.frame_count - 1));
    }
    if (cache_) {
        const std::lock_guard<std::mutex> lock(cache_->mutex);
        if (const auto& kept = cache_->frames[static_cast<size_t>(index)]) return *kept;
    }
    RgbdFrame f;
    f.index = index;
    f.color = readPng(framePath(path_, "color", index), CV_8UC3, info_.intrinsics);
    f.depth_mm = readPng(framePath(path_, "depth", index), CV_16UC1, info_.intrinsics);
    if (cache_) {
        const std::size_t bytes = f.color.total() * f.color.elemSize() + f.depth_mm.total() * f.depth_mm.elemSize();
        const std::lock_guard<std::mutex> lock(cache_->mutex);
        auto& kept = cache_->frames[static_cast<size_t>(index)];
        if (!kept && cache_->bytes + bytes <= kKeptFrameBytes) {
            kept = f;
            cache_->bytes += bytes;
        }
    }
    return f;
}

RecordingInfo validateRecording(const fs::path& recording, const ProgressFn& progress) {
    const RecordingReader reader(recording);
    const int n = reader.frameCount();
    for (const char* kind : {"color", "depth"}) {
        const fs::path dir = recording / kind;
        if (!fs::is_directory(dir)) throw InputError(dir.string() + ": folder is missing");
        std::set<int> present;
        for (const auto& entry : fs::directory_iterator(dir)) {
            const std::string name = entry.path().filename().string();
            const int index = frameIndexOf(name);
            if (index < 0) throw InputError(entry.path().string() + ": unexpected file (frames are NNNNNN.png)");
            if (index >= n) {
                throw InputError(entry.path().string() + ": extra frame; recording.json says frame_count " +
                                 std::to_string(n));
            }
            present.insert(index);
        }
        for (int i = 0; i < n; ++i) {
            if (!present.count(i))
                throw InputError(framePath(recording, kind, i).string() + ": frame image is missing");
        }
    }
    for (int i = 0; i < n; ++i) {
        reader.readFrame(i);
        if (progress && !progress(i + 1, n)) break;
    }
    return reader.info();
}

namespace {
constexpr std::size_t kEncoders = 2;


}  // namespace

RecordingWriter::RecordingWriter(fs::path target, RecordingInfo info)
    : staged_(std::move(target), "recording"), info_(std::move(info)) {
    std::error_code ec;
    if (!fs::create_directories(staged_.path() / "color", ec) ||
        !fs::create_directories(staged_.path() / "depth", ec)) {
        throw InputError(staged_.path().string() + ": cannot create the recording's temporary folder (" + ec.message() +
                         ")");
    }
    // Two encoders: a VGA frame's two PNGs take about one core's 30 fps, and a sensor gives 30 fps.
    for (std::size_t i = 0; i < kEncoders; ++i) encoders_.emplace_back([this] { encodeLoop(); });
}

RecordingWriter::~RecordingWriter() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stopping_ = true;
        if (!staged_.committed()) queue_.clear();  // abandoned: nothing more to encode
    }
    changed_.notify_all();
    for (std::thread& encoder : encoders_) encoder.join();  // before staged_ removes an uncommitted folder
}

void RecordingWriter::writeFrame(const RgbdFrame& frame) {
    if (frame.index != frames_written_) {
        throw InputError("frame " + std::to_string(frame.index) + ": frames must be written in order; expected " +
                         std::to_string(frames_written_));
    }
    checkFrameImage(frame.color, CV_8UC3, info_.intrinsics, "colour", frame.index);
    checkFrameImage(frame.depth_mm, CV_16UC1, info_.intrinsics, "depth", frame.index);
    std::unique_lock<std::mutex> lock(mutex_);
    if (error_) std::rethrow_exception(error_);
    // Bounds the memory in flight: a frame for each encoder and one waiting.
    changed_.wait(lock, [&] { return queue_.size() < kEncoders + 1 || error_; });
    if (error_) std::rethrow_exception(error_);
    RgbdFrame copy;
    copy.index = frame.index;
    copy.color = frame.color.clone();
    copy.depth_mm = frame.depth_mm.clone();
    queue_.push_back(std::move(copy));
    ++frames_written_;
    lock.unlock();
    changed_.notify_all();
}

void RecordingWriter::encodeLoop() {
    // Fast settings: sensor-noisy colour barely compresses beyond Huffman coding, and run-length
    // coding keeps depth (flat regions, 0 for no reading) small; the default settings cost several
    // times the time for a few per cent of size.
    const std::vector<int> color_png = {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY,
                                        cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY};
    const std::vector<int> depth_png = {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY,
                                        cv::IMWRITE_PNG_STRATEGY_RLE};
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
        changed_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
        if (queue_.empty()) return;  // stopping with nothing left
        RgbdFrame frame = std::move(queue_.front());
        queue_.pop_front();
        ++busy_;
        lock.unlock();
        std::exception_ptr failure;
        for (const auto& [kind, img] : {std::pair<const char*, const cv::Mat&>{"color", frame.color},
                                        std::pair<const char*, const cv::Mat&>{"depth", frame.depth_mm}}) {
            const fs::path file = framePath(staged_.path(), kind, frame.index);
            if (!cv::imwrite(file.string(), img, std::string(kind) == "color" ? color_png : depth_png)) {
                failure = std::make_exception_ptr(InputError(file.string() + ": cannot write PNG"));
                break;
            }
            std::error_code ec;
            if (const auto size = fs::file_size(file, ec); !ec) bytes_written_ += size;
        }
        lock.lock();
        --busy_;
        if (failure && !error_) error_ = failure;
        changed_.notify_all();
    }
}

void RecordingWriter::drain() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return (queue_.empty() && busy_ == 0) || error_; });
    if (error_) std::rethrow_exception(error_);
}

void RecordingWriter::writeSideFile(const std::string& name, const std::string& contents) {
    std::ofstream out(staged_.path() / name, std::ios::binary | std::ios::trunc);
    out << contents;
    if (!out) throw InputError((staged_.path() / name).string() + ": cannot write file");
}

fs::path RecordingWriter::commit() {
    if (staged_.committed()) return staged_.target();
    drain();
    if (frames_written_ < 1) throw InputError(staged_.target().string() + ": a recording needs at least one frame");
    const Eigen::Quaterniond q(info_.X_WC.linear());
    const auto& K = info_.intrinsics;
    nlohmann::json doc = {
        {"format", kRecordingFormat},
        {"version", kRecordingVersion},
        {"frame_count", frames_written_},
        {"fps", info_.fps},
        {"intrinsics",
         {{"width", K.width}, {"height", K.height}, {"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy}}},
        {"depth_unit_m", kDepthUnitM},
        {"X_WC", info_.camera_pose_known ? poseToJson(info_.X_WC) : nlohmann::json()},
        {"source", info_.source},
    };
    writeJsonFileAtomic(staged_.path() / "recording.json", doc);
    staged_.commit();
    return staged_.target();
}

}  // namespace grasp::rgbd
