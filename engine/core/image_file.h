// Reading image files so that a broken one gets our one-line message naming it, and nothing on
// stderr: a PNG's chunks are walked and their CRCs checked before it is decoded (libpng would print
// "libpng error: ..." itself for a truncated or corrupt file, beside our message).
#pragma once

#include <filesystem>

#include <opencv2/core.hpp>

namespace grasp {

/// The image in `path` as stored (cv::IMREAD_UNCHANGED). Throws InputError naming the file when it
/// is missing, truncated, corrupt (a chunk's CRC does not match) or not an image OpenCV reads.
cv::Mat readImageFile(const std::filesystem::path& path);

/// Writes `image`, encoded as the path's extension says (.png, .jpg), atomically: a reader, or
/// whatever is left after a crash, sees the old file or the new one, whole. Throws InputError naming
/// the file when the image cannot be encoded or written.
void writeImageFileAtomic(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace grasp
