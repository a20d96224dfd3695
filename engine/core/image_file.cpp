#include "core/image_file.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <zlib.h>

#include "core/atomic_file.h"
#include "core/errors.h"

namespace fs = std::filesystem;

namespace grasp {

namespace {

constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

std::uint32_t bigEndian32(const unsigned char* p) {
    return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

// Empty when the PNG's chunk structure is whole (every CRC right, IHDR first, IEND last), else why not.
std::string pngStructureFault(const std::vector<unsigned char>& bytes) {
    size_t at = sizeof kPngSignature;
    bool first = true;
    while (true) {
        if (at + 8 > bytes.size()) return "truncated (it ends before its IEND chunk)";
        const std::uint32_t length = bigEndian32(&bytes[at]);
        const std::string type(reinterpret_cast<const char*>(&bytes[at + 4]), 4);
        if (length > bytes.size() || at + 12 + length > bytes.size())
            return "truncated (chunk " + type + " runs past the end of the file)";
        if (first && type != "IHDR") return "corrupt (its first chunk is not IHDR)";
        first = false;
        const std::uint32_t stored = bigEndian32(&bytes[at + 8 + length]);
        const auto computed = static_cast<std::uint32_t>(crc32(0L, &bytes[at + 4], length + 4));
        if (stored != computed) return "corrupt (the CRC of chunk " + type + " does not match its contents)";
        at += 12 + length;
        if (type == "IEND") return "";
    }
}

}  // namespace

cv::Mat readImageFile(const fs::path& path) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) throw InputError(path.string() + ": the image file is missing");
    std::ifstream in(path, std::ios::binary);
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.eof() && in.fail()) throw InputError(path.string() + ": cannot read the file");
    const bool png = bytes.size() >= sizeof kPngSignature &&
                     std::memcmp(bytes.data(), kPngSignature, sizeof kPngSignature) == 0;
    if (png) {
        const std::string fault = pngStructureFault(bytes);
        if (!fault.empty()) throw InputError(path.string() + ": the PNG is " + fault);
    } else if (path.extension() == ".png") {
        throw InputError(path.string() + ": not a PNG (its first bytes are not the PNG signature)");
    }
    cv::Mat image;
    try {
        image = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception& e) {
        throw InputError(path.string() + ": unreadable image (" + e.msg + ")");
    }
    if (image.empty()) throw InputError(path.string() + ": unreadable image (unknown or corrupt format)");
    return image;
}

void writeImageFileAtomic(const fs::path& path, const cv::Mat& image) {
    std::vector<unsigned char> encoded;
    bool ok = false;
    try {
        ok = !image.empty() && cv::imencode(path.extension().string(), image, encoded);
    } catch (const cv::Exception&) {
        ok = false;  // an extension or an image type the encoder does not take
    }
    if (!ok) throw InputError(path.string() + ": cannot encode the image as " + path.extension().string());
    writeFileAtomic(path, std::string(encoded.begin(), encoded.end()));
}

}  // namespace grasp
