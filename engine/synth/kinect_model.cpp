#include "synth/kinect_model.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/errors.h"

namespace grasp::synth {

Eigen::Isometry3d HeadCamera::X_WC() const {
    if (std::abs(head_yaw_rad) > 1.22173 + 1e-9)
        throw InputError("HEAD_JOINT0 " + std::to_string(head_yaw_rad) + " rad is outside +-1.22173");
    if (head_pitch_rad < -0.349066 - 1e-9 || head_pitch_rad > 1.22173 + 1e-9)
        throw InputError("HEAD_JOINT1 " + std::to_string(head_pitch_rad) + " rad is outside -0.349066..1.22173");
    Eigen::Isometry3d X_WHead = Eigen::Isometry3d::Identity();
    X_WHead.translation() = Eigen::Vector3d(0, 0, 0.5695);  // CHEST_JOINT0 at 0: chest frame = W
    X_WHead.linear() = (Eigen::AngleAxisd(head_yaw_rad, Eigen::Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(head_pitch_rad, Eigen::Vector3d::UnitY()))
                           .toRotationMatrix();
    Eigen::Isometry3d X_HeadC = Eigen::Isometry3d::Identity();
    // Optical frame: z_C along the link's x (where the head looks), x_C along -y, y_C along -z.
    X_HeadC.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    X_HeadC.translation() = mount_in_head;
    return X_WHead * X_HeadC;
}

double axialSigmaM(double z, double theta) {
    theta = std::clamp(theta, 0.0, M_PI / 2 - 1e-3);
    const double grazing = theta * theta / ((M_PI / 2 - theta) * (M_PI / 2 - theta));
    return 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4) + 0.0001 / std::sqrt(z) * grazing;
}

double disparityStepM(double z) { return 2.85e-3 * z * z; }

namespace {

// The Kinect's readings of an ideal depth image before noise: 1 where it reads the surface. Fills
// cos_to_ray (CV_64FC1) with each read pixel's |cos| of the angle between the ray and the surface.
cv::Mat readableSurface(const cv::Mat& depth_m, const rgbd::PinholeIntrinsics& K, const KinectNoiseOptions& o,
                        cv::Mat& cos_to_ray) {
    const int w = depth_m.cols, h = depth_m.rows;
    cv::Mat readable(h, w, CV_8UC1, cv::Scalar(0));
    cos_to_ray = cv::Mat(h, w, CV_64FC1, cv::Scalar(1.0));
    auto z_at = [&](int u, int v) { return depth_m.at<float>(v, u); };
    auto in_range = [&](float z) { return z >= o.min_range_m && z <= o.max_range_m; };
    if (!o.depth_noise) {
        for (int v = 0; v < h; ++v)
            for (int u = 0; u < w; ++u) readable.at<std::uint8_t>(v, u) = in_range(z_at(u, v)) ? 1 : 0;
        return readable;
    }
    // The projector sits to the camera's right, so a nearer surface up to the shadow width
    // f b (1/z_near - 1/z_far) pixels to the right hides a pixel from the pattern. With inverse
    // depth w = 1/z that is: some k >= 2 with w[u+k] - k/(f b) > w[u], i.e. the largest
    // g[j] = w[j] - j/(f b) over the window (u+2 .. u+48] beats w[u] - u/(f b); a monotonic queue
    // finds each window's largest g in one pass per row.
    const double shadow_scale = K.fx * o.baseline_m;
    cv::Mat shadow(h, w, CV_8UC1, cv::Scalar(0));
    {
        std::vector<double> g(w);
        std::vector<int> queue(w);
        for (int v = 0; v < h; ++v) {
            for (int j = 0; j < w; ++j) {
                const float z = z_at(j, v);
                g[j] = z > 0 ? 1.0 / z - j / shadow_scale : -1e30;
            }
            int head = 0, tail = 0;  // queue[head..tail) holds indices with decreasing g
            for (int u = w - 1; u >= 0; --u) {
                const int enter = u + 2;
                if (enter < w) {
                    while (tail > head && g[queue[tail - 1]] <= g[enter]) --tail;
                    queue[tail++] = enter;
                }
                while (tail > head && queue[head] > u + 48) ++head;
                const float z = z_at(u, v);
                if (z > 0 && tail > head && g[queue[head]] > 1.0 / z - u / shadow_scale)
                    shadow.at<std::uint8_t>(v, u) = 1;
            }
        }
    }
    // Points in C for normals (central differences of the ideal surface), from per-column and
    // per-row ray factors so each costs two multiplications.
    std::vector<float> ray_x(w), ray_y(h);
    for (int u = 0; u < w; ++u) ray_x[u] = static_cast<float>((u - K.cx) / K.fx);
    for (int v = 0; v < h; ++v) ray_y[v] = static_cast<float>((v - K.cy) / K.fy);
    auto point = [&](int u, int v) {
        const float z = z_at(u, v);
        return Eigen::Vector3f(ray_x[u] * z, ray_y[v] * z, z);
    };
    const double cos_limit = std::cos(o.grazing_limit_deg * M_PI / 180.0);
    for (int v = 1; v < h - 1; ++v) {
        for (int u = 1; u < w - 1; ++u) {
            const float z = z_at(u, v);
            if (!in_range(z)) continue;
            // Depth discontinuity next to this pixel: a mixed pixel, no reading.
            const float zl = z_at(u - 1, v), zr = z_at(u + 1, v), zu = z_at(u, v - 1), zd = z_at(u, v + 1);
            const float jump = 0.03f * z;
            if (zl <= 0 || zr <= 0 || zu <= 0 || zd <= 0 || std::abs(zl - z) > jump || std::abs(zr - z) > jump ||
                std::abs(zu - z) > jump || std::abs(zd - z) > jump)
                continue;
            if (shadow.at<std::uint8_t>(v, u)) continue;
            const double cos_theta = surfaceCosToRay(point(u, v), point(u - 1, v), point(u + 1, v), point(u, v - 1),
                                                     point(u, v + 1));
            if (cos_theta < cos_limit) continue;  // grazing: the pattern is too stretched to match
            readable.at<std::uint8_t>(v, u) = 1;
            cos_to_ray.at<double>(v, u) = cos_theta;
        }
    }
    return readable;
}

}  // namespace

cv::Mat kinectReadable(const cv::Mat& depth_m, const rgbd::PinholeIntrinsics& K, const KinectNoiseOptions& options) {
    cv::Mat cos_to_ray;
    return readableSurface(depth_m, K, options, cos_to_ray);
}

cv::Mat kinectDepth(const cv::Mat& depth_m, const rgbd::PinholeIntrinsics& K, const KinectNoiseOptions& o,
                    NoiseRng& rng) {
    const int w = depth_m.cols, h = depth_m.rows;
    cv::Mat out(h, w, CV_16UC1, cv::Scalar(0));
    cv::Mat cos_to_ray;
    const cv::Mat readable = readableSurface(depth_m, K, o, cos_to_ray);
    auto z_at = [&](int u, int v) { return depth_m.at<float>(v, u); };
    if (!o.depth_noise) {
        for (int v = 0; v < h; ++v)
            for (int u = 0; u < w; ++u)
                if (readable.at<std::uint8_t>(v, u))
                    out.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(z_at(u, v) * 1000.0f));
        return out;
    }
    auto unit = [&](NoiseRng& r) { return static_cast<double>(r.gaussian()); };
    auto in_range = [&](float z) { return z >= o.min_range_m && z <= o.max_range_m; };
    for (int v = 1; v < h - 1; ++v) {
        for (int u = 1; u < w - 1; ++u) {
            if (!readable.at<std::uint8_t>(v, u)) continue;
            const float z = z_at(u, v);
            const float jump = 0.03f * z;
            const double cos_theta = cos_to_ray.at<double>(v, u);
            // The grazing term of the noise model matters only past about 30 degrees.
            const double theta = cos_theta > 0.87 ? 0.0 : std::acos(cos_theta);
            // Lateral noise: the reading comes from a pixel displaced by the lateral error.
            const int du = std::clamp(static_cast<int>(std::lround(o.lateral_sigma_px * unit(rng))), -2, 2);
            const int dv = std::clamp(static_cast<int>(std::lround(o.lateral_sigma_px * unit(rng))), -2, 2);
            double zs = z_at(std::clamp(u + du, 0, w - 1), std::clamp(v + dv, 0, h - 1));
            if (!in_range(static_cast<float>(zs)) || std::abs(zs - z) > jump) zs = z;
            zs += axialSigmaM(zs, theta) * unit(rng);
            // Disparity is measured in 1/8 px steps, so depth takes values 1 / (q k).
            const double q = 2.85e-3;
            const double k = std::round(1.0 / (q * zs));
            zs = 1.0 / (q * k);
            if (zs < o.min_range_m || zs > o.max_range_m) continue;
            out.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(zs * 1000.0 + 0.5);
        }
    }
    return out;
}

void kinectColor(cv::Mat& bgr, double gain, const KinectNoiseOptions& o, NoiseRng& rng) {
    if (!o.color_noise) return;
    auto noise = [&](NoiseRng& r) { return o.color_sigma * r.gaussian(); };
    const double cx = 0.5 * bgr.cols, cy = 0.5 * bgr.rows, r2max = cx * cx + cy * cy;
    for (int v = 0; v < bgr.rows; ++v) {
        auto* row = bgr.ptr<cv::Vec3b>(v);
        for (int u = 0; u < bgr.cols; ++u) {
            // Lighting: an overall gain and a gentle fall-off towards the corners.
            const double r2 = ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / r2max;
            const double g = gain * (1.0 - 0.08 * r2);
            for (int c = 0; c < 3; ++c) row[u][c] = cv::saturate_cast<std::uint8_t>(row[u][c] * g + noise(rng));
        }
    }
}

}  // namespace grasp::synth
