// The sensors' own libraries, as far as this machine has them: a Kinect dump played back through
// libfreenect's real calls (its fakenect playback library), and OpenNI2 with no device attached.
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "capture/kinect_depth.h"
#include "rgbd/recording.h"
#include "support/cli_runner.h"
#include "support/random_recording.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;
using namespace grasp;

namespace {

const fs::path kFakenectDir = "/usr/lib/x86_64-linux-gnu/fakenect";

// What a Kinect records, as fakenect-record writes it: INDEX.txt naming d-TIME-STAMP.pgm (raw 11-bit
// depth, 640x480 uint16 in host order after a one-line header) and r-TIME-STAMP.ppm (RGB) per frame.
void writeFakenectDump(const rgbd::RecordingReader& rec, const fs::path& dir) {
    fs::create_directories(dir);
    std::ofstream index(dir / "INDEX.txt");
    for (int i = 0; i < rec.frameCount(); ++i) {
        const rgbd::RgbdFrame f = rec.readFrame(i);
        const double t = 1294101520.0 + i / 30.0;
        char depth_name[96], rgb_name[96];
        std::snprintf(depth_name, sizeof depth_name, "d-%f-%u.pgm", t, 1000u * static_cast<unsigned>(i));
        std::snprintf(rgb_name, sizeof rgb_name, "r-%f-%u.ppm", t + 0.001, 1000u * static_cast<unsigned>(i) + 500u);
        std::vector<std::uint16_t> raw(640 * 480);
        for (int p = 0; p < 640 * 480; ++p) raw[size_t(p)] = capture::kinectMmToRaw(f.depth_mm.ptr<std::uint16_t>()[p]);
        std::ofstream d(dir / depth_name, std::ios::binary);
        d << "P5 640 480 65535\n";
        d.write(reinterpret_cast<const char*>(raw.data()), static_cast<std::streamsize>(raw.size() * 2));
        std::vector<std::uint8_t> rgb(640 * 480 * 3);
        for (int p = 0; p < 640 * 480; ++p)
            for (int c = 0; c < 3; ++c) rgb[size_t(3 * p + c)] = f.color.data[3 * p + 2 - c];
        std::ofstream r(dir / rgb_name, std::ios::binary);
        r << "P6 640 480 255\n";
        r.write(reinterpret_cast<const char*>(rgb.data()), static_cast<std::streamsize>(rgb.size()));
        index << depth_name << "\n" << rgb_name << "\n";
    }
}

}  // namespace

TEST(KinectDepth, RawDisparityAndMillimetresByLibfreenectsFormula) {
    // freenect_raw_to_mm with the default zero plane: raw 800 is 1193.78 mm, 600 is 705.93 mm.
    EXPECT_EQ(capture::kinectRawToMm(800), 1193);
    EXPECT_EQ(capture::kinectRawToMm(600), 705);
    EXPECT_EQ(capture::kinectRawToMm(capture::kKinectNoReading), 0);
    EXPECT_EQ(capture::kinectMmToRaw(0), capture::kKinectNoReading);
    // Within the sensor's range every depth comes back within one raw step (a few mm at 1 m).
    for (int mm = 500; mm <= 4000; mm += 7) {
        const int back = capture::kinectRawToMm(capture::kinectMmToRaw(static_cast<std::uint16_t>(mm)));
        EXPECT_LE(std::abs(back - mm), mm < 1500 ? 4 : 40) << mm << " mm";
    }
}

TEST(Freenect, AKinectDumpPlaysBackThroughLibfreenectFrameForFrame) {
    if (!fs::exists(kFakenectDir / "libfreenect.so.0.5"))
        GTEST_SKIP() << kFakenectDir << " is absent (Debian: libfreenect0.5 ships it): fakenect is not tested";
    test::TempDir tmp;
    const rgbd::RecordingReader original(test::writeRandomRecording(tmp / "original", 6, 640, 480));
    writeFakenectDump(original, tmp / "dump");
    const test::CliResult r = test::runCli("record --source freenect --out '" + (tmp / "captured").string() + "'",
                                           "FAKENECT_PATH='" + (tmp / "dump").string() + "' LD_LIBRARY_PATH='" +
                                               kFakenectDir.string() + "' ");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const rgbd::RecordingReader captured(tmp / "captured");
    ASSERT_EQ(captured.frameCount(), 6) << r.output;
    for (int i = 0; i < 6; ++i) {
        const rgbd::RgbdFrame a = original.readFrame(i), b = captured.readFrame(i);
        EXPECT_EQ(cv::norm(a.color, b.color, cv::NORM_INF), 0.0) << "colour of frame " << i;
        // The depth as the dump holds it: the raw value written, converted back.
        int wrong = 0;
        for (int p = 0; p < 640 * 480; ++p)
            wrong += b.depth_mm.ptr<std::uint16_t>()[p] !=
                     capture::kinectRawToMm(capture::kinectMmToRaw(a.depth_mm.ptr<std::uint16_t>()[p]));
        EXPECT_EQ(wrong, 0) << "depth of frame " << i;
    }
    EXPECT_NE(captured.info().source.find("fakenect"), std::string::npos);
}

TEST(OpenNi2, WithoutADeviceTheErrorIsOneLineNamingTheDrivers) {
    const test::CliResult r = test::runCli("record --source openni2 --out /tmp/never-written-openni2 --frames 1");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("error: openni2: no device found (OpenNI2 loaded drivers"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("PS1080"), std::string::npos) << "the Xtion's driver is named: " << r.output;
    EXPECT_FALSE(fs::exists("/tmp/never-written-openni2"));
}
