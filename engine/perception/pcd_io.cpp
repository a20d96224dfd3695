#include "perception/pcd_io.h"

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include "core/errors.h"

namespace grasp::perception {

PcdCloud readPcd(const std::filesystem::path& path) {
    if (!std::filesystem::exists(path)) throw InputError(path.string() + ": no such file");
    pcl::PCLPointCloud2 blob;
    pcl::PCDReader reader;
    if (reader.read(path.string(), blob) < 0) throw InputError(path.string() + ": not a readable PCD file");
    bool has_xyz = false, has_rgb = false;
    int fields_xyz = 0;
    for (const auto& f : blob.fields) {
        fields_xyz += f.name == "x" || f.name == "y" || f.name == "z";
        has_rgb = has_rgb || f.name == "rgb" || f.name == "rgba";
    }
    has_xyz = fields_xyz == 3;
    if (!has_xyz) throw InputError(path.string() + ": the PCD file has no x, y, z fields");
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
