// The importers and the replay source (engine/capture) against the recording they came from: a
// recording written out as a TUM RGB-D folder or a PCD sequence imports back pixel for pixel, and
// the real PCL grabber sequence in ../shared/data imports with the intrinsics its sensor had.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <chrono>
#include <functional>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "capture/frame_source.h"
#include "capture/record.h"
#include "core/errors.h"
#include "perception/pcd_io.h"
#include "rgbd/recording.h"
#include "support/random_recording.h"
#include "support/same_frames.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;
using namespace grasp;

namespace {

// The recording as a TUM folder: depth at 5000 per metre, depth stamped 5 ms after colour.
void writeTum(const rgbd::RecordingReader& rec, const fs::path& dir, int skip_depth = -1) {
    fs::create_directories(dir / "rgb");
    fs::create_directories(dir / "depth");
    std::ofstream rgb_list(dir / "rgb.txt"), depth_list(dir / "depth.txt");
    rgb_list << "# color images\n# timestamp filename\n";
    depth_list << "# depth maps\n";
    for (int i = 0; i < rec.frameCount(); ++i) {
        const rgbd::RgbdFrame f = rec.readFrame(i);
        const double t = 1305031102.175304 + i / 30.0;
        char name[64];
        std::snprintf(name, sizeof name, "%.6f.png", t);
        cv::imwrite((dir / "rgb" / name).string(), f.color);
        rgb_list << std::fixed << t << " rgb/" << name << "\n";
        if (i == skip_depth) continue;
        cv::Mat tum_depth;
        f.depth_mm.convertTo(tum_depth, CV_16UC1, 5.0);
        std::snprintf(name, sizeof name, "%.6f.png", t + 0.005);
        cv::imwrite((dir / "depth" / name).string(), tum_depth);
        depth_list << std::fixed << t + 0.005 << " depth/" << name << "\n";
    }
}

// The recording as organised XYZRGBA clouds (ASCII PCD), one per frame, as PCL's grabber names them.
void writePcdSequence(const rgbd::RecordingReader& rec, const fs::path& dir) {
    fs::create_directories(dir);
    const rgbd::PinholeIntrinsics& k = rec.info().intrinsics;
    for (int i = 0; i < rec.frameCount(); ++i) {
        const rgbd::RgbdFrame f = rec.readFrame(i);
        char name[64];
        std::snprintf(name, sizeof name, "frame_20121214T1422%02d.%06d.pcd", 10 + i / 4, (i % 4) * 250000);
        std::ofstream out(dir / name);
        out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgba\nSIZE 4 4 4 4\n"
            << "TYPE F F F U\nCOUNT 1 1 1 1\nWIDTH " << k.width << "\nHEIGHT " << k.height
            << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << k.width * k.height << "\nDATA ascii\n";
        for (int v = 0; v < k.height; ++v)
            for (int u = 0; u < k.width; ++u) {
                const cv::Vec3b c = f.color.at<cv::Vec3b>(v, u);
                const std::uint32_t rgba = 0xff000000u | (std::uint32_t(c[2]) << 16) | (std::uint32_t(c[1]) << 8) |
                                           c[0];
                const int mm = f.depth_mm.at<std::uint16_t>(v, u);
                if (mm == 0) {
                    out << "nan nan nan " << rgba << "\n";
                    continue;
                }
                const float z = static_cast<float>(mm / 1000.0);
                const float x = static_cast<float>((u - k.cx) * z / k.fx),
                            y = static_cast<float>((v - k.cy) * z / k.fy);
                char line[96];
                std::snprintf(line, sizeof line, "%.9g %.9g %.9g %u\n", x, y, z, rgba);
                out << line;
            }
    }
}


std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no InputError)";
}

}  // namespace

TEST(TumImport, ARecordingWrittenAsTumImportsBackPixelForPixel) {
    test::TempDir tmp;
    // VGA, as TUM's sequences are: its default intrinsics need the principal point inside the image.
    const rgbd::RecordingReader original(test::writeRandomRecording(tmp / "original", 5, 640, 480));
    writeTum(original, tmp / "tum");
    const auto source = capture::openFrameSource((tmp / "tum").string(), {}, false);
    const capture::RecordReport report = capture::recordFromSource(*source, tmp / "imported", {});
    EXPECT_EQ(report.frames, 5);
    EXPECT_EQ(report.stats.unpaired, 0);
    const rgbd::RecordingReader imported(tmp / "imported");
    test::expectSameFrames(original, imported);
    EXPECT_NEAR(imported.info().fps, 30.0, 1e-3);
    // TUM carries no intrinsics: its defaults, at the images' size; no camera pose.
    EXPECT_EQ(imported.info().intrinsics.width, 640);
    EXPECT_DOUBLE_EQ(imported.info().intrinsics.fx, 525.0);
    EXPECT_DOUBLE_EQ(imported.info().intrinsics.cy, 239.5);
    EXPECT_FALSE(imported.info().camera_pose_known);
    EXPECT_NE(errorOf([&] { rgbd::requireCameraPose(imported.info(), imported.path()); }).find("X_WC"),
              std::string::npos);
}

TEST(TumImport, ColourWithoutDepthIsCountedAndGivenIntrinsicsKept) {
    test::TempDir tmp;
    const rgbd::RecordingReader original(test::writeRandomRecording(tmp / "original", 6));
    writeTum(original, tmp / "tum", 2);
    const auto source = capture::openTumFolder(tmp / "tum",
                                               capture::parseIntrinsics("52.9,51.0,32.1,24.7", "--intrinsics"));
    const capture::RecordReport report = capture::recordFromSource(*source, tmp / "imported", {});
    EXPECT_EQ(report.frames, 5);
    EXPECT_EQ(report.stats.unpaired, 1) << "the colour image of frame 2 has no depth";
    EXPECT_DOUBLE_EQ(rgbd::RecordingReader(tmp / "imported").info().intrinsics.fx, 52.9);
    // TUM's defaults do not fit these small images: refused before anything is written.
    const std::string outside = errorOf([&] { capture::openTumFolder(tmp / "tum", {}); });
    EXPECT_NE(outside.find("(319.5, 239.5) lies outside the 64x48 images"), std::string::npos) << outside;
}

TEST(TumImport, BadFoldersGetOneLineAndLeaveNothing) {
    test::TempDir tmp;
    const rgbd::RecordingReader original(test::writeRandomRecording(tmp / "original", 4));
    writeTum(original, tmp / "tum");
    auto importError = [&] {
        return errorOf([&] {
            const auto source = capture::openFrameSource((tmp / "tum").string(), {52.0, 52.0, 32.0, 24.0, true}, false);
            capture::recordFromSource(*source, tmp / "imported", {});
        });
    };
    // A depth image of another size than its colour image, half-way through.
    const std::string third_depth = [&] {
        std::ifstream list(tmp / "tum" / "depth.txt");
        std::string line, t, file;
        for (int n = 0; std::getline(list, line);)
            if (line[0] != '#' && n++ == 2) std::istringstream(line) >> t >> file;
        return file;
    }();
    cv::imwrite((tmp / "tum" / third_depth).string(), cv::Mat(24, 32, CV_16UC1, cv::Scalar(4000)));
    EXPECT_NE(importError().find(third_depth + ": the depth image is 32x24"), std::string::npos) << importError();
    EXPECT_FALSE(fs::exists(tmp / "imported")) << "nothing under the target's name";
    for (const auto& e : fs::directory_iterator(tmp.path()))
        EXPECT_EQ(e.path().filename().string().find(".imported"), std::string::npos) << "left behind: " << e.path();
    // 8-bit depth; no depth at all; an unreadable list.
    cv::imwrite((tmp / "tum" / third_depth).string(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(40)));
    EXPECT_NE(importError().find("expected 16-bit"), std::string::npos) << importError();
    std::ofstream(tmp / "tum" / "depth.txt", std::ios::trunc) << "# nothing\n";
    EXPECT_NE(importError().find("depth.txt: lists no image"), std::string::npos) << importError();
    std::ofstream(tmp / "tum" / "depth.txt", std::ios::trunc) << "1305031102.2 depth/a.png\nnot a line\n";
    EXPECT_NE(importError().find("depth.txt: line 2"), std::string::npos) << importError();
}

TEST(PcdSequenceImport, OrganisedCloudsImportBackWithTheirIntrinsicsFitted) {
    test::TempDir tmp;
    const rgbd::RecordingReader original(test::writeRandomRecording(tmp / "original", 5));
    writePcdSequence(original, tmp / "pcd");
    const auto source = capture::openFrameSource((tmp / "pcd").string(), {}, false);
    const capture::RecordReport report = capture::recordFromSource(*source, tmp / "imported", {});
    EXPECT_EQ(report.frames, 5);
    const rgbd::RecordingReader imported(tmp / "imported");
    test::expectSameFrames(original, imported);
    const rgbd::PinholeIntrinsics &k = imported.info().intrinsics, &truth = original.info().intrinsics;
    EXPECT_NEAR(k.fx, truth.fx, 1e-3);
    EXPECT_NEAR(k.fy, truth.fy, 1e-3);
    EXPECT_NEAR(k.cx, truth.cx, 1e-3);
    EXPECT_NEAR(k.cy, truth.cy, 1e-3);
    EXPECT_NEAR(imported.info().fps, 4.0, 1e-6) << "the grabber names are 0.25 s apart";
}

TEST(PcdSequenceImport, UnorganisedOrMismatchedCloudsAreRefused) {
    test::TempDir tmp;
    const rgbd::RecordingReader original(test::writeRandomRecording(tmp / "original", 2));
    writePcdSequence(original, tmp / "pcd");
    const rgbd::RecordingReader small(test::writeRandomRecording(tmp / "small", 1, 32, 24));
    writePcdSequence(small, tmp / "other");
    const fs::path odd = tmp / "pcd" / "frame_20121214T142211.500000.pcd";
    fs::copy_file(fs::directory_iterator(tmp / "other")->path(), odd);
    const std::string mismatch = errorOf([&] {
        const auto source = capture::openPcdSequence(tmp / "pcd", {});
        capture::recordFromSource(*source, tmp / "imported", {});
    });
    EXPECT_NE(mismatch.find(odd.string() + ": the cloud is 32x24, the sequence's first 64x48"), std::string::npos)
        << mismatch;
    EXPECT_FALSE(fs::exists(tmp / "imported"));
    fs::create_directories(tmp / "flat");
    std::ofstream(tmp / "flat" / "a.pcd")
        << "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
           "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
           "0 0 1 0\n0.1 0 1 0\n";
    EXPECT_NE(errorOf([&] { capture::openPcdSequence(tmp / "flat", {}); }).find("not organised"), std::string::npos);
}

TEST(PcdSequenceImport, ThePclGrabberSequenceImportsWithItsSensorsIntrinsics) {
    const fs::path seq = fs::path(GRASP_SHARED_DATA_DIR) / "pcl" / "grabber_seq";
    if (!fs::exists(seq)) GTEST_SKIP() << seq << " is absent (../shared/data): the real PCD sequence is not tested";
    test::TempDir tmp;
    const auto source = capture::openFrameSource(seq.string(), {}, false);
    const capture::RecordReport report = capture::recordFromSource(*source, tmp / "imported", {});
    EXPECT_EQ(report.frames, 3);
    const rgbd::RecordingReader imported(tmp / "imported");
    const rgbd::PinholeIntrinsics& k = imported.info().intrinsics;
    EXPECT_EQ(k.width, 640);
    EXPECT_EQ(k.height, 480);
    // ORIGIN.md: f = 525, c = (320, 240) per the sibling pclzf/*.xml.
    EXPECT_NEAR(k.fx, 525.0, 2.0);
    EXPECT_NEAR(k.fy, 525.0, 2.0);
    EXPECT_NEAR(k.cx, 320.0, 2.0);
    EXPECT_NEAR(k.cy, 240.0, 2.0);
    EXPECT_NEAR(imported.info().fps, 2.0 / 0.518183, 0.01) << "frames 0.25 s apart by their names";
    // ORIGIN.md: ~271 500 of 307 200 points finite in each (88 %); each pixel's depth is its point's z.
    std::vector<fs::path> clouds;
    for (const auto& e : fs::directory_iterator(seq)) clouds.push_back(e.path());
    std::sort(clouds.begin(), clouds.end());
    for (int i = 0; i < 3; ++i) {
        const rgbd::RgbdFrame f = imported.readFrame(i);
        EXPECT_NEAR(cv::countNonZero(f.depth_mm) / 307200.0, 0.88, 0.02) << "frame " << i;
        const perception::PcdCloud cloud = perception::readPcd(clouds[static_cast<size_t>(i)]);
        int wrong = 0;
        for (int v = 0; v < 480; ++v)
            for (int u = 0; u < 640; ++u) {
                const float z = cloud.points[static_cast<size_t>(v * 640 + u)].z();
                const int want = std::isfinite(z) ? static_cast<int>(std::lround(z * 1000.0f)) : 0;
                wrong += f.depth_mm.at<std::uint16_t>(v, u) != want ||
                         f.color.at<cv::Vec3b>(v, u) != cloud.bgr[static_cast<size_t>(v * 640 + u)];
            }
        EXPECT_EQ(wrong, 0) << clouds[static_cast<size_t>(i)];
    }
    rgbd::validateRecording(imported.path());
}

TEST(Replay, PlaysARecordingAtItsFrameRateFrameForFrame) {
    test::TempDir tmp;
    const rgbd::RecordingReader original(test::writeRandomRecording(tmp / "original", 9));
    const auto source = capture::openFrameSource("replay:" + (tmp / "original").string(), {}, true);
    const auto start = std::chrono::steady_clock::now();
    capture::RecordOptions options;
    options.max_frames = 7;
    const capture::RecordReport report = capture::recordFromSource(*source, tmp / "recorded", options);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(report.frames, 7);
    EXPECT_GE(seconds, 6 / 30.0 - 1e-3) << "paced at 30 fps";
    EXPECT_NEAR(report.source_seconds, 6 / 30.0, 1e-9);
    const rgbd::RecordingReader recorded(tmp / "recorded");
    ASSERT_EQ(recorded.frameCount(), 7);
    for (int i = 0; i < 7; ++i)
        EXPECT_EQ(cv::norm(original.readFrame(i).depth_mm, recorded.readFrame(i).depth_mm, cv::NORM_INF), 0.0);
    EXPECT_TRUE(recorded.info().camera_pose_known) << "our recordings carry X_WC";
}

// A recording whose scene is still for `still` frames, then a block 30 cm nearer the camera covers a
// twentieth of the image: what a hand entering does to the depth. X_WC is not known, as from a sensor.
fs::path stillThenMoving(const fs::path& dir, int still, int frames) {
    rgbd::RecordingInfo info;
    info.intrinsics = {160, 120, 140.0, 140.0, 79.5, 59.5};
    info.camera_pose_known = false;
    rgbd::RecordingWriter writer(dir, info);
    for (int i = 0; i < frames; ++i) {
        rgbd::RgbdFrame f;
        f.index = i;
        f.color = cv::Mat(120, 160, CV_8UC3, cv::Scalar(90, 120, 160));
        f.depth_mm = cv::Mat(120, 160, CV_16UC1, cv::Scalar(1000));
        if (i >= still) f.depth_mm(cv::Rect(10, 10, 40, 24)).setTo(700);
        writer.writeFrame(f);
    }
    return writer.commit();
}

TEST(Record, TheStillStartIsCheckedForObservesReference) {
    test::TempDir tmp;
    auto record = [&](int still, int frames) {
        const fs::path source = stillThenMoving(tmp / ("source_" + std::to_string(still)), still, frames);
        const auto replay = capture::openFrameSource("replay:" + source.string(), {}, false);
        return capture::recordFromSource(*replay, tmp / ("recorded_" + std::to_string(still)), {});
    };
    const capture::RecordReport whole = record(40, 40);
    EXPECT_EQ(whole.still_start_frames, 30) << "a second at 30 fps is watched";
    EXPECT_EQ(whole.start_end_frame, -1);
    EXPECT_EQ(capture::stillStartAccount(whole).rfind("reference: the first 30 frames (1.00 s) are still", 0), 0u)
        << capture::stillStartAccount(whole);

    const capture::RecordReport short_start = record(12, 40);
    EXPECT_EQ(short_start.still_start_frames, 12);
    EXPECT_EQ(short_start.start_end_frame, 12);
    EXPECT_NE(short_start.start_end_reason.find("of the depth changed from frame 0"), std::string::npos)
        << short_start.start_end_reason;
    EXPECT_EQ(capture::stillStartAccount(short_start).rfind("note: only the first 12 frames (0.40 s) are still", 0), 0u)
        << capture::stillStartAccount(short_start);

    const capture::RecordReport too_short = record(3, 40);
    EXPECT_EQ(too_short.start_end_frame, 3);
    EXPECT_EQ(capture::stillStartAccount(too_short).rfind(
                  "warning: only the first 3 frames (0.10 s) are still (frame 3: ", 0),
              0u)
        << capture::stillStartAccount(too_short);
    EXPECT_EQ(too_short.frames, 40) << "the check warns; the recording is kept whole";
}

TEST(CaptureOptions, CameraPoseAndIntrinsicsAreParsedOrRefusedWithTheField) {
    const Eigen::Isometry3d X = capture::parseCameraPose("0.1,0.2,1.5,0,1,0,0", "--camera-pose");
    EXPECT_NEAR((X.translation() - Eigen::Vector3d(0.1, 0.2, 1.5)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((X.linear() * Eigen::Vector3d::UnitY() - Eigen::Vector3d(0, -1, 0)).norm(), 0.0, 1e-12);
    EXPECT_NE(errorOf([] { capture::parseCameraPose("1,2,3", "--camera-pose"); }).find("--camera-pose '1,2,3'"),
              std::string::npos);
    EXPECT_NE(errorOf([] { capture::parseCameraPose("0,0,0,2,0,0,0", "--camera-pose"); }).find("norm"),
              std::string::npos);
    EXPECT_NE(errorOf([] { capture::parseIntrinsics("525,x,1,2", "--intrinsics"); }).find("--intrinsics"),
              std::string::npos);
    EXPECT_NE(errorOf([] { capture::parseIntrinsics("0,525,1,2", "--intrinsics"); }).find("positive"),
              std::string::npos);
}
