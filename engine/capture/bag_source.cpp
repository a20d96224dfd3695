// A ROS1 bag (rosbag's own reader) as a stream of frames: sensor_msgs/Image colour and depth,
// CompressedImage colour (jpeg, png) and 16UC1 compressedDepth, CameraInfo for the intrinsics. The
// topics are found by type and name (the depth one has "depth" in its name) unless given, and
// listed in every message about them. Colour and depth pair by header stamp (stamp_pairing.h).
#include <algorithm>
#include <deque>
#include <map>
#include <memory>
#include <set>
#include <vector>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "capture/bag_structure.h"
#include "capture/frame_source.h"
#include "capture/ros_images.h"
#include "capture/stamp_pairing.h"
#include "core/errors.h"

namespace fs = std::filesystem;

namespace grasp::capture {

namespace {

constexpr const char* kImage = "sensor_msgs/Image";
constexpr const char* kCompressed = "sensor_msgs/CompressedImage";
constexpr const char* kCameraInfo = "sensor_msgs/CameraInfo";

struct StampedImage {
    double stamp_s;
    cv::Mat image;
};

bool hasDepthInName(const std::string& topic) { return topic.find("depth") != std::string::npos; }

class BagSource : public FrameSource {
public:
    BagSource(const fs::path& file, const BagTopics& given, const GivenIntrinsics& intrinsics, double tolerance_s)
        : file_(file.string()), tolerance_s_(tolerance_s) {
        checkBagStructure(file);
        try {
            bag_.open(file_, rosbag::bagmode::Read);
            chooseTopics(given);
            readIntrinsics(intrinsics);
            countFrames();
            view_ = std::make_unique<rosbag::View>(bag_, rosbag::TopicQuery(std::vector<std::string>{color_, depth_}));
            it_ = view_->begin();
        } catch (const rosbag::BagException& e) {
            throw InputError(file_ + ": not a readable ROS bag (" + e.what() + ")");
        }
        info_.recording.camera_pose_known = false;
        info_.recording.source = "import:bag:" + file_;
    }
    const SourceInfo& info() const override { return info_; }
    SourceStats stats() const override { return stats_; }

    std::optional<TimedFrame> next() override {
        auto stamp = [](const StampedImage& s) { return s.stamp_s; };
        try {
            while (true) {
                if (auto pair = pairFront(color_queue_, depth_queue_, tolerance_s_, stamp, stats_.unpaired)) {
                    requireSameSize(pair->first.image, pair->second.image,
                                    file_ + ": frame " + std::to_string(stats_.delivered), color_, depth_);
                    TimedFrame f{{stats_.delivered, pair->first.image, pair->second.image}, pair->first.stamp_s};
                    ++stats_.delivered;
                    return f;
                }
                if (it_ == view_->end()) break;
                take(*it_);
                ++it_;
            }
        } catch (const rosbag::BagException& e) {
            throw InputError(file_ + ": the bag is damaged after " + std::to_string(stats_.delivered) + " frames (" +
                             e.what() + ")");
        }
        stats_.unpaired += static_cast<int>(color_queue_.size() + depth_queue_.size());
        color_queue_.clear();
        depth_queue_.clear();
        return std::nullopt;
    }

private:
    std::string topicList() const {
        std::string list;
        for (const auto& [topic, type] : topics_) list += (list.empty() ? "" : ", ") + topic + " [" + type + "]";
        return list.empty() ? "none" : list;
    }

    void chooseTopics(const BagTopics& given) {
        rosbag::View all(bag_);
        for (const rosbag::ConnectionInfo* c : all.getConnections()) topics_.emplace(c->topic, c->datatype);
        auto typeOf = [&](const std::string& topic) {
            const auto it = topics_.find(topic);
            return it == topics_.end() ? std::string() : it->second;
        };
        auto isImage = [&](const std::string& topic) {
            const std::string type = typeOf(topic);
            return type == kImage || type == kCompressed;
        };
        color_ = given.color;
        depth_ = given.depth;
        info_topic_ = given.info;
        for (const auto& [topic, type] : topics_) {
            if (!isImage(topic)) continue;
            if (hasDepthInName(topic)) {
                if (depth_.empty()) depth_ = topic;
            } else if (color_.empty()) {
                color_ = topic;
            }
        }
        if (depth_.empty() || !isImage(depth_))
            throw InputError(file_ + ": no depth image topic (its topics: " + topicList() +
                             "): a recording needs depth registered to the colour; name them with --topics");
        if (color_.empty() || !isImage(color_))
            throw InputError(file_ + ": no colour image topic (its topics: " + topicList() +
                             "); name it with --topics");
        if (info_topic_.empty()) {
            // The camera_info beside the colour topic, else any.
            const std::string ns = color_.substr(0, color_.rfind('/'));
            for (const auto& [topic, type] : topics_)
                if (type == kCameraInfo && (info_topic_.empty() || topic.rfind(ns, 0) == 0)) info_topic_ = topic;
        }
        color_compressed_ = typeOf(color_) == kCompressed;
        depth_compressed_ = typeOf(depth_) == kCompressed;
    }

    void readIntrinsics(const GivenIntrinsics& given) {
        rgbd::RecordingInfo& info = info_.recording;
        if (given.given) {
            // The size from the first colour image.
            rosbag::View colour(bag_, rosbag::TopicQuery(color_));
            for (const rosbag::MessageInstance& m : colour) {
                const StampedImage first = decode(m, true);
                info.intrinsics = {first.image.cols, first.image.rows, given.fx, given.fy, given.cx, given.cy};
                requireFittingIntrinsics(info.intrinsics, file_);
                return;
            }
            throw InputError(file_ + ": " + color_ + " holds no image");
        }
        if (info_topic_.empty())
            throw InputError(file_ + ": no sensor_msgs/CameraInfo topic (its topics: " + topicList() +
                             "); give the camera's --intrinsics fx,fy,cx,cy");
        rosbag::View infos(bag_, rosbag::TopicQuery(info_topic_));
        for (const rosbag::MessageInstance& m : infos)
            if (const auto k = m.instantiate<sensor_msgs::CameraInfo>()) {
                info.intrinsics = intrinsicsFrom(*k);
                requireFittingIntrinsics(info.intrinsics, file_ + ": " + info_topic_);
                return;
            }
        throw InputError(file_ + ": " + info_topic_ + " holds no CameraInfo message; give --intrinsics fx,fy,cx,cy");
    }

    // The frame count and rate from the colour messages' times in the bag (no image is decoded).
    void countFrames() {
        rosbag::View colour(bag_, rosbag::TopicQuery(color_));
        std::vector<double> times;
        for (const rosbag::MessageInstance& m : colour) times.push_back(m.getTime().toSec());
        std::vector<double> intervals;
        for (size_t i = 1; i < times.size(); ++i) intervals.push_back(times[i] - times[i - 1]);
        std::nth_element(intervals.begin(), intervals.begin() + intervals.size() / 2, intervals.end());
        const double median = intervals.empty() ? 0.0 : intervals[intervals.size() / 2];
        info_.recording.fps = median > 0 ? 1.0 / median : 30.0;
        info_.frame_count = static_cast<int>(times.size());
        if (tolerance_s_ < 0) tolerance_s_ = 0.5 / info_.recording.fps;
    }

    StampedImage decode(const rosbag::MessageInstance& m, bool is_color) const {
        const std::string where = file_ + ": " + m.getTopic();
        if (is_color ? color_compressed_ : depth_compressed_) {
            const auto msg = m.instantiate<sensor_msgs::CompressedImage>();
            if (!msg) throw InputError(where + ": a message that is not a " + kCompressed);
            return {msg->header.stamp.toSec(),
                    is_color ? colorFromCompressed(*msg, where) : depthFromCompressed(*msg, where)};
        }
        const auto msg = m.instantiate<sensor_msgs::Image>();
        if (!msg) throw InputError(where + ": a message that is not a " + kImage);
        return {msg->header.stamp.toSec(), is_color ? colorFromImage(*msg, where) : depthFromImage(*msg, where)};
    }

    void take(const rosbag::MessageInstance& m) {
        const bool is_color = m.getTopic() == color_;
        (is_color ? color_queue_ : depth_queue_).push_back(decode(m, is_color));
    }

    std::string file_;
    rosbag::Bag bag_;
    std::map<std::string, std::string> topics_;  ///< topic -> message type
    std::string color_, depth_, info_topic_;
    bool color_compressed_ = false, depth_compressed_ = false;
    double tolerance_s_;
    std::unique_ptr<rosbag::View> view_;
    rosbag::View::iterator it_;
    std::deque<StampedImage> color_queue_, depth_queue_;
    SourceInfo info_;
    SourceStats stats_;
};

}  // namespace

std::unique_ptr<FrameSource> openBag(const fs::path& file, const BagTopics& topics, const GivenIntrinsics& intrinsics,
                                     double pair_tolerance_s) {
    if (!fs::is_regular_file(file)) throw InputError(file.string() + ": no such bag file");
    return std::make_unique<BagSource>(file, topics, intrinsics, pair_tolerance_s);
}

}  // namespace grasp::capture
