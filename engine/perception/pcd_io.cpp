#include "perception/pcd_io.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include "core/errors.h"

namespace grasp::perception {

namespace {

// The whole of `token` is a number (strtod's syntax, nan and inf included).
bool isNumber(const std::string& token) {
    char* end = nullptr;
    std::strtod(token.c_str(), &end);
    return end != token.c_str() && *end == '\0';
}

// The fields a cloud needs, as value positions in a point (a field of COUNT n takes n values).
struct AsciiLayout {
    long long values = 0;        ///< per point
    int x = -1, y = -1, z = -1;  ///< value positions, -1: absent
    int rgb = -1;
    bool rgb_is_float = false;  ///< PCL's packed float (its bits are the colour), else an integer
};

// An ASCII body, read here rather than by PCL, which crashes on some malformed ones (found by
// fuzzing): `points` lines of `layout.values` numbers each.
template <class Bad>
void readAsciiBody(std::istream& in, const AsciiLayout& layout, long long points, PcdCloud& out, const Bad& bad) {
    std::string line, token;
    std::vector<std::string> values;
    while (std::getline(in, line)) {
        if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
        const std::string point = "point " + std::to_string(out.points.size());
        if (static_cast<long long>(out.points.size()) == points) bad("the body has more than POINTS points");
        std::istringstream words(line);
        values.clear();
        while (words >> token) {
            if (!isNumber(token)) bad(point + " holds a value that is not a number");
            values.push_back(token);
        }
        if (static_cast<long long>(values.size()) != layout.values)
            bad(point + " has " + std::to_string(values.size()) + " values, not " + std::to_string(layout.values));
        const auto coordinate = [&](int at) { return std::strtof(values[static_cast<size_t>(at)].c_str(), nullptr); };
        out.points.emplace_back(coordinate(layout.x), coordinate(layout.y), coordinate(layout.z));
        std::uint32_t packed = 0;
        if (layout.rgb >= 0) {
            const std::string& v = values[static_cast<size_t>(layout.rgb)];
            if (layout.rgb_is_float) {
                const float f = std::strtof(v.c_str(), nullptr);
                std::memcpy(&packed, &f, 4);
            } else {
                packed = static_cast<std::uint32_t>(std::strtoull(v.c_str(), nullptr, 10));
            }
        }
        out.bgr.emplace_back(packed & 0xff, (packed >> 8) & 0xff, (packed >> 16) & 0xff);
    }
    if (static_cast<long long>(out.points.size()) != points)
        bad("the body has " + std::to_string(out.points.size()) + " points, not POINTS " + std::to_string(points));
}

// PCL's reader trusts the header (an empty file, or a binary body shorter than it says, crashes it:
// found by fuzzing), so the header is checked here first: every line PCL needs, consistent field
// lists, width x height points, and a body as long as a binary header says. An ASCII body is read
// here too: the cloud is returned; a binary one is left to PCL.
std::optional<PcdCloud> readHeaderAndAsciiBody(const std::filesystem::path& path) {
    const std::string file = path.string();
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(file + ": cannot open the PCD file");
    in.seekg(0, std::ios::end);
    const std::streamoff file_size = in.tellg();
    in.seekg(0);
    auto bad = [&](const std::string& why) -> void { throw InputError(file + ": not a readable PCD file: " + why); };
    std::map<std::string, std::vector<std::string>> header;
    std::string line;
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty() || line[0] == '#') continue;
        for (const char c : line)
            if ((static_cast<unsigned char>(c) < 0x20 && c != '\t') || static_cast<unsigned char>(c) >= 0x7f)
                bad("a header line holds a control or non-ASCII character");
        std::istringstream words(line);
        std::string key, word;
        words >> key;
        // PCL stumbles over a line it does not know (a crash, found by fuzzing): only its own keys.
        static const std::set<std::string> known = {"VERSION", "FIELDS", "COLUMNS",   "SIZE",   "TYPE", "COUNT",
                                                    "WIDTH",   "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
        if (!known.count(key)) bad("'" + key.substr(0, 20) + "' is not a PCD header line");
        std::vector<std::string>& values = header[key];
        while (words >> word) values.push_back(word);
        if (key == "DATA") break;
    }
    if (!header.count("FIELDS") && header.count("COLUMNS")) header["FIELDS"] = header["COLUMNS"];  // PCD 0.5's name
    for (const char* key : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS", "DATA"})
        if (!header.count(key) || header[key].empty()) bad(std::string("no ") + key + " line");
    const size_t fields = header["FIELDS"].size();
    for (const std::string& name : header["FIELDS"])
        if (name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_") !=
            std::string::npos)
            bad("a field name may hold letters, digits and _ only");
    if (header["SIZE"].size() != fields || header["TYPE"].size() != fields ||
        (header.count("COUNT") && header["COUNT"].size() != fields))
        bad("FIELDS, SIZE, TYPE and COUNT must list as many entries");
    const auto number = [&](const std::string& text, const char* what) {
        if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos)
            bad(std::string(what) + " must be a whole number below 10^9");
        return std::stoll(text);
    };
    long long point_bytes = 0;
    AsciiLayout layout;
    for (size_t i = 0; i < fields; ++i) {
        const long long size = number(header["SIZE"][i], "SIZE");
        const std::string& type = header["TYPE"][i];
        const long long count = header.count("COUNT") ? number(header["COUNT"][i], "COUNT") : 1;
        if (size != 1 && size != 2 && size != 4 && size != 8) bad("SIZE must be 1, 2, 4 or 8");
        if (type != "I" && type != "U" && type != "F") bad("TYPE must be I, U or F");
        if (type == "F" && size != 4 && size != 8) bad("a TYPE F field must have SIZE 4 or 8");
        if (count < 1) bad("COUNT must be at least 1");
        const std::string& name = header["FIELDS"][i];
        const int at = static_cast<int>(layout.values);
        if (name == "x") layout.x = at;
        if (name == "y") layout.y = at;
        if (name == "z") layout.z = at;
        if (name == "rgb" || name == "rgba") layout.rgb = at, layout.rgb_is_float = type == "F";
        point_bytes += size * count;
        layout.values += count;
    }
    for (const char* key : {"VERSION", "WIDTH", "HEIGHT", "POINTS", "DATA"})
        if (header.count(key) && header[key].size() != 1) bad(std::string(key) + " takes one value");
    if (header.count("VIEWPOINT") && (header["VIEWPOINT"].size() != 7 ||
                                      !std::all_of(header["VIEWPOINT"].begin(), header["VIEWPOINT"].end(), isNumber)))
        bad("VIEWPOINT takes seven numbers");
    const long long width = number(header["WIDTH"][0], "WIDTH"), height = number(header["HEIGHT"][0], "HEIGHT");
    const long long points = number(header["POINTS"][0], "POINTS");
    if (width * height != points) bad("WIDTH x HEIGHT must equal POINTS");
    const std::string& data = header["DATA"][0];
    if (data != "ascii" && data != "binary" && data != "binary_compressed")
        bad("DATA must be ascii, binary or binary_compressed");
    const std::streamoff body = in.tellg() < 0 ? file_size : std::streamoff(in.tellg());
    if (data == "binary" && file_size - body < points * point_bytes)
        bad("the binary body is shorter than POINTS x the point's size");
    if (data == "binary_compressed") {
        std::uint32_t sizes[2] = {0, 0};  // compressed, uncompressed
        if (file_size - body < 8 || !in.read(reinterpret_cast<char*>(sizes), 8)) bad("the compressed body is missing");
        if (sizes[1] != static_cast<std::uint64_t>(points * point_bytes) || file_size - body - 8 < sizes[0])
            bad("the compressed body's sizes do not match the header");
    }
    if (data != "ascii") return std::nullopt;
    if (layout.x < 0 || layout.y < 0 || layout.z < 0) throw InputError(file + ": the PCD file has no x, y, z fields");
    if (points == 0) bad("it holds no points");
    PcdCloud cloud;
    cloud.width = static_cast<int>(width), cloud.height = static_cast<int>(height);
    cloud.has_color = layout.rgb >= 0;
    readAsciiBody(in, layout, points, cloud, bad);
    return cloud;
}

}  // namespace

PcdCloud readPcd(const std::filesystem::path& path) {
    if (!std::filesystem::exists(path)) throw InputError(path.string() + ": no such file");
    if (std::optional<PcdCloud> ascii = readHeaderAndAsciiBody(path)) return std::move(*ascii);
    pcl::PCLPointCloud2 blob;
    pcl::PCDReader reader;
    try {
        if (reader.read(path.string(), blob) < 0) throw InputError(path.string() + ": not a readable PCD file");
    } catch (const std::exception& e) {  // PCL's header parser throws the standard library's errors
        if (dynamic_cast<const InputError*>(&e)) throw;
        throw InputError(path.string() + ": not a readable PCD file (" + e.what() + ")");
    }
    bool has_xyz = false, has_rgb = false;
    int fields_xyz = 0;
    for (const auto& f : blob.fields) {
        fields_xyz += f.name == "x" || f.name == "y" || f.name == "z";
        has_rgb = has_rgb || f.name == "rgb" || f.name == "rgba";
    }
    has_xyz = fields_xyz == 3;
    if (!has_xyz) throw InputError(path.string() + ": the PCD file has no x, y, z fields");
    if (blob.width == 0 || blob.height == 0 ||
        blob.data.size() != static_cast<size_t>(blob.width) * blob.height * blob.point_step)
        throw InputError(path.string() + ": the PCD file's points do not match its WIDTH x HEIGHT");
    pcl::PointCloud<pcl::PointXYZRGBA> cloud;
    pcl::fromPCLPointCloud2(blob, cloud);
    PcdCloud out;
    out.width = static_cast<int>(cloud.width);
    out.height = static_cast<int>(cloud.height);
    out.has_color = has_rgb;
    out.points.reserve(cloud.size());
    out.bgr.reserve(cloud.size());
    for (const auto& p : cloud.points) {
        out.points.emplace_back(p.x, p.y, p.z);
        out.bgr.emplace_back(has_rgb ? cv::Vec3b(p.b, p.g, p.r) : cv::Vec3b(0, 0, 0));
    }
    return out;
}

void writeLabelPcd(const std::filesystem::path& path, const PcdCloud& in, const std::vector<int>& labels) {
    if (labels.size() != in.points.size()) throw InputError(path.string() + ": one label per point is needed");
    pcl::PointCloud<pcl::PointXYZL> cloud;
    cloud.width = static_cast<std::uint32_t>(in.width);
    cloud.height = static_cast<std::uint32_t>(in.height);
    cloud.is_dense = false;
    cloud.points.resize(in.points.size());
    for (size_t i = 0; i < in.points.size(); ++i) {
        cloud.points[i].x = in.points[i].x();
        cloud.points[i].y = in.points[i].y();
        cloud.points[i].z = in.points[i].z();
        cloud.points[i].label = static_cast<std::uint32_t>(labels[i]);
    }
    if (pcl::io::savePCDFileBinary(path.string(), cloud) < 0) throw InputError(path.string() + ": cannot write");
}

}  // namespace grasp::perception
