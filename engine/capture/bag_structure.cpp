#include "capture/bag_structure.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/errors.h"

namespace grasp::capture {

namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::uint8_t kOpChunk = 0x05, kOpChunkInfo = 0x06, kOpFileHeader = 0x03;

class BagWalker {
public:
    BagWalker(const std::filesystem::path& file, std::vector<char> bytes)
        : file_(file.string()), bytes_(std::move(bytes)) {}

    void check() {
        const size_t magic = sizeof kMagic - 1;
        if (bytes_.size() < magic || std::memcmp(bytes_.data(), kMagic, magic) != 0)
            fail(0, "does not start with \"#ROSBAG V2.0\"");
        walk(magic, bytes_.size(), true);
        if (index_pos_ && !top_records_.count(index_pos_))
            fail(index_pos_, "the file header's index_pos is not a record");
        for (std::uint64_t chunk : chunk_positions_)
            if (!top_records_.count(chunk)) fail(chunk, "a chunk position in the index is not a record");
    }

private:
    [[noreturn]] void fail(std::uint64_t at, const std::string& why) const {
        throw InputError(file_ + ": not a readable ROS bag: " + why + " (byte " + std::to_string(at) + ")");
    }
    std::uint32_t u32(size_t at) const {
        std::uint32_t v;
        std::memcpy(&v, bytes_.data() + at, 4);  // little-endian, as the bag format and x86 are
        return v;
    }

    // The records in [begin, end); at the top level, their offsets and what the index names.
    void walk(size_t begin, size_t end, bool top) {
        size_t at = begin;
        while (at < end) {
            if (top) top_records_.insert(at);
            if (end - at < 4) fail(at, "a record's header length is cut off");
            const std::uint32_t header_len = u32(at);
            if (header_len > end - at - 4) fail(at, "a record's header runs past the end");
            const std::map<std::string, std::string> fields = headerFields(at + 4, header_len);
            const size_t data_at = at + 4 + header_len;
            if (end - data_at < 4) fail(data_at, "a record's data length is cut off");
            const std::uint32_t data_len = u32(data_at);
            if (data_len > end - data_at - 4) fail(data_at, "a record's data runs past the end");
            const auto op = fields.find("op");
            if (op == fields.end() || op->second.size() != 1) fail(at, "a record has no op field");
            const auto u64Field = [&](const char* name) {
                const auto f = fields.find(name);
                if (f == fields.end() || f->second.size() != 8)
                    fail(at, std::string("a record's ") + name + " is not 8 bytes");
                std::uint64_t v;
                std::memcpy(&v, f->second.data(), 8);
                return v;
            };
            const std::uint8_t kind = static_cast<std::uint8_t>(op->second[0]);
            if (top && kind == kOpFileHeader) index_pos_ = u64Field("index_pos");
            if (top && kind == kOpChunkInfo) chunk_positions_.push_back(u64Field("chunk_pos"));
            if (top && kind == kOpChunk) {
                const auto compression = fields.find("compression");
                if (compression == fields.end()) fail(at, "a chunk has no compression field");
                if (compression->second == "none") walk(data_at + 4, data_at + 4 + data_len, false);
            }
            at = data_at + 4 + data_len;
        }
    }

    // name=value fields, each with its 4-byte length, filling exactly `len` bytes at `at`.
    std::map<std::string, std::string> headerFields(size_t at, size_t len) const {
        std::map<std::string, std::string> fields;
        const size_t end = at + len;
        while (at < end) {
            if (end - at < 4) fail(at, "a header field's length is cut off");
            const std::uint32_t field_len = u32(at);
            if (field_len > end - at - 4) fail(at, "a header field runs past its header");
            const char* field = bytes_.data() + at + 4;
            const char* equals = static_cast<const char*>(std::memchr(field, '=', field_len));
            if (!equals || equals == field) fail(at, "a header field has no name=value");
            fields[std::string(field, equals)] = std::string(equals + 1, field + field_len);
            at += 4 + field_len;
        }
        return fields;
    }

    std::string file_;
    std::vector<char> bytes_;
    std::set<std::uint64_t> top_records_;
    std::uint64_t index_pos_ = 0;
    std::vector<std::uint64_t> chunk_positions_;
};

}  // namespace

void checkBagStructure(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(file.string() + ": cannot open the ROS bag");
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    BagWalker(file, std::move(bytes)).check();
}

}  // namespace grasp::capture
