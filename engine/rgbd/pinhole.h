// The pinhole camera model shared by the sensor, the renderer and perception.
#pragma once

#include <Eigen/Core>

namespace grasp::rgbd {

/// Intrinsics of a pinhole camera in OpenCV's convention: pixel (u, v) has its centre at integer
/// coordinates, u to the right, v down; the optical frame C has x right, y down, z forward.
struct PinholeIntrinsics {
    int width = 640;    ///< pixels
    int height = 480;   ///< pixels
    double fx = 525.0;  ///< focal length, pixels
    double fy = 525.0;
    double cx = 319.5;  ///< principal point, pixels
    double cy = 239.5;

    /// The Kinect v1 registered stream's usual default (virtual-kinect.md).
    static PinholeIntrinsics kinectV1() { return {}; }

    /// Pixel of a point p_CP in front of the camera (z > 0).
    Eigen::Vector2d project(const Eigen::Vector3d& p_CP) const {
        return {fx * p_CP.x() / p_CP.z() + cx, fy * p_CP.y() / p_CP.z() + cy};
    }
    /// The point in C at depth z (metres, along the optical axis) seen at pixel (u, v).
    Eigen::Vector3d backProject(double u, double v, double z) const {
        return {(u - cx) / fx * z, (v - cy) / fy * z, z};
    }
    bool operator==(const PinholeIntrinsics& o) const {
        return width == o.width && height == o.height && fx == o.fx && fy == o.fy && cx == o.cx && cy == o.cy;
    }
};

}  // namespace grasp::rgbd
