// The importers, each over a folder or file built from the fuzzer's bytes and read to its last
// frame: a TUM RGB-D folder (the bytes are rgb.txt and depth.txt, split at the first NUL, beside
// two valid frames they may name), a PCD sequence (the bytes are one cloud of the folder), a ROS
// bag. GRASP_FUZZ_READER picks the importer at build time.
#include <algorithm>

#include <opencv2/imgcodecs.hpp>

#include "capture/frame_source.h"
#include "fuzz_input.h"

namespace {

void readToTheEnd(grasp::capture::FrameSource& source) {
    for (int frames = 0; frames < 1000 && source.next(); ++frames) {
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace grasp;
    const capture::GivenIntrinsics intrinsics;  // TUM's defaults, not given: the importers fit or default
#if GRASP_FUZZ_READER == 1
    const auto dir = fuzz::scratchFolder() / "tum";
    static const bool frames_written = [&] {
        std::filesystem::create_directories(dir / "rgb");
        std::filesystem::create_directories(dir / "depth");
        cv::imwrite((dir / "rgb/1.png").string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar(40, 90, 200)));
        cv::imwrite((dir / "depth/1.png").string(), cv::Mat(480, 640, CV_16UC1, cv::Scalar(5000)));
        return true;
    }();
    (void)frames_written;
    const std::uint8_t* split = std::find(data, data + size, std::uint8_t(0));
    fuzz::writeInput("tum/rgb.txt", data, static_cast<std::size_t>(split - data));
    const std::uint8_t* rest = split == data + size ? split : split + 1;
    fuzz::writeInput("tum/depth.txt", rest, static_cast<std::size_t>(data + size - rest));
    fuzz::expectCleanAnswer([&] { readToTheEnd(*capture::openTumFolder(dir, intrinsics)); });
#elif GRASP_FUZZ_READER == 2
    const auto path = fuzz::writeInput("pcd/frame_0001.pcd", data, size);
    fuzz::expectCleanAnswer([&] { readToTheEnd(*capture::openPcdSequence(path.parent_path(), intrinsics)); });
#else
    const auto path = fuzz::writeInput("input.bag", data, size);
    fuzz::expectCleanAnswer([&] { readToTheEnd(*capture::openBag(path, {}, intrinsics)); });
#endif
    return 0;
}
