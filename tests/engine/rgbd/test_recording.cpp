// Recordings: bit-exact round trip, atomic writes, and every validation fault with its message,
// through the library and through `grasp-studio validate` (exit code 1).
#include <array>
#include <cstdio>
#include <fstream>
#include <functional>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"
#include "rgbd/recording.h"
#include "support/cli_runner.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;
using namespace grasp;
using namespace grasp::rgbd;

namespace {

RecordingInfo smallInfo() {
    RecordingInfo info;
    info.fps = 15.0;
    info.intrinsics = {64, 48, 60.5, 61.25, 31.75, 23.5};
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
    X.translation() = Eigen::Vector3d(0.123456789, -0.5, 0.75);
    info.X_WC = X;
    info.source = "test";
    return info;
}

RgbdFrame randomFrame(int index, const PinholeIntrinsics& K, std::mt19937& rng) {
    RgbdFrame f;
    f.index = index;
    f.color.create(K.height, K.width, CV_8UC3);
    f.depth_mm.create(K.height, K.width, CV_16UC1);
    std::uniform_int_distribution<int> byte(0, 255), depth(0, 65535);
    for (int v = 0; v < K.height; ++v)
        for (int u = 0; u < K.width; ++u) {
            f.color.at<cv::Vec3b>(v, u) = cv::Vec3b(byte(rng), byte(rng), byte(rng));
            f.depth_mm.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(depth(rng));
        }
    return f;
}

fs::path writeSmallRecording(const fs::path& target, int frames, std::vector<RgbdFrame>* written = nullptr) {
    std::mt19937 rng(42);
    RecordingWriter writer(target, smallInfo());
    for (int i = 0; i < frames; ++i) {
        RgbdFrame f = randomFrame(i, smallInfo().intrinsics, rng);
        writer.writeFrame(f);
        if (written) written->push_back(f);
    }
    return writer.commit();
}

bool sameBytes(const cv::Mat& a, const cv::Mat& b) {
    return a.type() == b.type() && a.size() == b.size() && std::equal(a.datastart, a.dataend, b.datastart);
}

void editJson(const fs::path& file, const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json doc;
    std::ifstream(file) >> doc;
    edit(doc);
    std::ofstream(file, std::ios::trunc) << doc.dump(2);
}

}  // namespace

TEST(Recording, RoundTripIsBitExact) {
    test::TempDir tmp;
    std::vector<RgbdFrame> written;
    const fs::path rec = writeSmallRecording(tmp / "rec", 4, &written);
    const RecordingReader reader(rec);
    const RecordingInfo expected = smallInfo();
    EXPECT_EQ(reader.frameCount(), 4);
    EXPECT_EQ(reader.info().fps, expected.fps);
    EXPECT_TRUE(reader.info().intrinsics == expected.intrinsics);
    EXPECT_EQ(reader.info().source, "test");
    EXPECT_LT((reader.info().X_WC.matrix() - expected.X_WC.matrix()).cwiseAbs().maxCoeff(), 1e-15);
    for (int i = 0; i < 4; ++i) {
        const RgbdFrame f = reader.readFrame(i);
        EXPECT_TRUE(sameBytes(f.color, written[i].color)) << "colour of frame " << i;
        EXPECT_TRUE(sameBytes(f.depth_mm, written[i].depth_mm)) << "depth of frame " << i;
    }
    EXPECT_NO_THROW(validateRecording(rec));
    // The PNG on disk is RGB: the first pixel's red byte is the Mat's third channel.
    const cv::Mat raw = cv::imread(framePath(rec, "color", 0).string(), cv::IMREAD_UNCHANGED);
    EXPECT_TRUE(sameBytes(raw, written[0].color));
}

TEST(Recording, AbandonedWriteLeavesNothing) {
    test::TempDir tmp;
    {
        RecordingWriter writer(tmp / "rec", smallInfo());
        std::mt19937 rng(1);
        writer.writeFrame(randomFrame(0, smallInfo().intrinsics, rng));
    }  // destroyed without commit
    EXPECT_TRUE(fs::is_empty(tmp.path())) << "a partial recording or temporary folder was left behind";
}

TEST(Recording, FailedRewriteKeepsTheOldRecording) {
    test::TempDir tmp;
    std::vector<RgbdFrame> original;
    const fs::path rec = writeSmallRecording(tmp / "rec", 2, &original);
    try {
        RecordingWriter writer(rec, smallInfo());
        RgbdFrame bad;
        bad.index = 0;
        bad.color = cv::Mat(10, 10, CV_8UC3, cv::Scalar(1, 2, 3));
        bad.depth_mm = cv::Mat(10, 10, CV_16UC1, cv::Scalar(5));
        writer.writeFrame(bad);
        FAIL() << "a wrongly sized frame was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("frame 0"), std::string::npos) << e.what();
    }
    const RecordingReader reader(rec);
    EXPECT_EQ(reader.frameCount(), 2);
    EXPECT_TRUE(sameBytes(reader.readFrame(1).depth_mm, original[1].depth_mm));
    EXPECT_EQ(std::distance(fs::directory_iterator(tmp.path()), fs::directory_iterator()), 1);
}

TEST(Recording, CommitReplacesAnOlderRecording) {
    test::TempDir tmp;
    writeSmallRecording(tmp / "rec", 3);
    writeSmallRecording(tmp / "rec", 2);
    EXPECT_EQ(RecordingReader(tmp / "rec").frameCount(), 2);
    EXPECT_NO_THROW(validateRecording(tmp / "rec"));  // no stale frame 2 left over
}

// Each fault: how to break a valid 3-frame recording, and what the message must say.
struct Fault {
    std::string name;
    std::function<void(const fs::path&)> apply;
    std::string message;
};

class RecordingFault : public ::testing::TestWithParam<Fault> {};

TEST_P(RecordingFault, IsReportedByLibraryAndCli) {
    const Fault& fault = GetParam();
    test::TempDir tmp;
    const fs::path rec = writeSmallRecording(tmp / "rec", 3);
    fault.apply(rec);
    try {
        validateRecording(rec);
        FAIL() << "fault '" << fault.name << "' was not detected";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(fault.message), std::string::npos)
            << "message: " << e.what() << "\nexpected to contain: " << fault.message;
    }
    const test::CliResult cli = test::runCli("validate " + rec.string());
    EXPECT_EQ(cli.exit_code, 1) << cli.output;
    EXPECT_NE(cli.output.find(fault.message), std::string::npos) << cli.output;
}

INSTANTIATE_TEST_SUITE_P(
    Validation, RecordingFault,
    ::testing::Values(
        Fault{"missing_frame", [](const fs::path& r) { fs::remove(framePath(r, "depth", 1)); },
              "depth/000001.png: frame image is missing"},
        Fault{"extra_frame",
              [](const fs::path& r) { fs::copy_file(framePath(r, "color", 0), framePath(r, "color", 3)); },
              "color/000003.png: extra frame; recording.json says frame_count 3"},
        Fault{"stray_file", [](const fs::path& r) { std::ofstream(r / "depth" / "notes.txt") << "x"; },
              "notes.txt: unexpected file"},
        Fault{"wrong_size",
              [](const fs::path& r) {
                  cv::imwrite(framePath(r, "color", 2).string(), cv::Mat(24, 32, CV_8UC3, cv::Scalar(9, 9, 9)));
              },
              "color/000002.png: image is 32x24, recording.json says 64x48"},
        Fault{"wrong_depth_bits",
              [](const fs::path& r) {
                  cv::imwrite(framePath(r, "depth", 0).string(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(7)));
              },
              "depth/000000.png: image is 8-bit with 1 channel, expected 16-bit"},
        Fault{"colour_as_gray",
              [](const fs::path& r) {
                  cv::imwrite(framePath(r, "color", 1).string(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(7)));
              },
              "color/000001.png: image is 8-bit with 1 channel, expected 8-bit 3-channel colour"},
        Fault{"unreadable_png",
              [](const fs::path& r) { std::ofstream(framePath(r, "color", 1), std::ios::trunc) << "not a png"; },
              "color/000001.png: not a PNG"},
        Fault{"bad_json",
              [](const fs::path& r) { std::ofstream(r / "recording.json", std::ios::trunc) << "{\"format\": "; },
              "recording.json: not valid JSON"},
        Fault{"missing_field",
              [](const fs::path& r) { editJson(r / "recording.json", [](auto& j) { j.erase("fps"); }); },
              "recording.json: field 'fps' is missing"},
        Fault{"missing_nested_field",
              [](const fs::path& r) { editJson(r / "recording.json", [](auto& j) { j["intrinsics"].erase("cy"); }); },
              "recording.json: field 'intrinsics.cy' is missing"},
        Fault{"wrong_type",
              [](const fs::path& r) { editJson(r / "recording.json", [](auto& j) { j["frame_count"] = "3"; }); },
              "field 'frame_count' must be an integer"},
        Fault{"wrong_format",
              [](const fs::path& r) { editJson(r / "recording.json", [](auto& j) { j["format"] = "tum-rgbd"; }); },
              "field 'format' must be \"grasp-studio-recording\""},
        Fault{"non_unit_quaternion",
              [](const fs::path& r) {
                  editJson(r / "recording.json", [](auto& j) { j["X_WC"]["rotation"] = {1.0, 0.2, 0.0, 0.0}; });
              },
              "field 'X_WC.rotation' is not a unit quaternion"},
        Fault{"depth_unit",
              [](const fs::path& r) { editJson(r / "recording.json", [](auto& j) { j["depth_unit_m"] = 0.0001; }); },
              "field 'depth_unit_m' is 0.0001, but depth PNGs of this format are millimetres"},
        Fault{"missing_folder", [](const fs::path& r) { fs::remove_all(r / "depth"); }, "depth: folder is missing"}),
    [](const ::testing::TestParamInfo<Fault>& info) { return info.param.name; });

TEST(Recording, ReaderRejectsFrameOutsideRange) {
    test::TempDir tmp;
    const RecordingReader reader(writeSmallRecording(tmp / "rec", 2));
    EXPECT_THROW(reader.readFrame(2), InputError);
    EXPECT_THROW(reader.readFrame(-1), InputError);
}

TEST(Recording, KeepingReaderDecodesEachFrameOnce) {
    test::TempDir tmp;
    std::vector<RgbdFrame> written;
    const fs::path rec = writeSmallRecording(tmp / "rec", 3, &written);
    const RecordingReader keeping(rec, FrameCaching::Keep);
    const RgbdFrame first = keeping.readFrame(1);
    // A copy of the reader shares what it kept: the same images, not decoded again.
    const RecordingReader copy = keeping;
    const RgbdFrame again = copy.readFrame(1);
    EXPECT_EQ(again.color.data, first.color.data);
    EXPECT_EQ(again.depth_mm.data, first.depth_mm.data);
    EXPECT_TRUE(sameBytes(again.color, written[1].color));
    EXPECT_TRUE(sameBytes(again.depth_mm, written[1].depth_mm));
    // Once kept, the files are not read again: a frame removed from disk still reads.
    fs::remove(framePath(rec, "color", 1));
    EXPECT_TRUE(sameBytes(keeping.readFrame(1).color, written[1].color));
    // A plain reader decodes every time, and says the file is gone.
    const RecordingReader plain(rec);
    EXPECT_NE(plain.readFrame(2).color.data, plain.readFrame(2).color.data);
    EXPECT_THROW(plain.readFrame(1), InputError);
    EXPECT_THROW(keeping.readFrame(3), InputError);
}

TEST(Recording, NotAFolder) {
    const test::CliResult cli = test::runCli("validate /nonexistent/recording");
    EXPECT_EQ(cli.exit_code, 1);
    EXPECT_NE(cli.output.find("/nonexistent/recording: not a recording folder"), std::string::npos) << cli.output;
}
