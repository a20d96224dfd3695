#include "synth/tabletop_demo.h"

#include <algorithm>
#include <cmath>

#include "render/renderer.h"
#include "synth/kinect_model.h"
#include "synth/motion.h"

namespace grasp::synth {

Eigen::Isometry3d headCameraPose() {
    const Eigen::Vector3d eye_W(0.08, 0.0, 0.5695 + 0.10);
    const Eigen::Vector3d target_W(0.45, 0.0, -0.10);
    return render::lookAt(eye_W, target_W);
}

void renderTabletopDemo(const std::filesystem::path& out, const TabletopDemoOptions& options,
                        const rgbd::ProgressFn& progress) {
    const TabletopScene scene;
    rgbd::RecordingInfo info;
    info.fps = options.fps;
    info.intrinsics = rgbd::PinholeIntrinsics::kinectV1();
    info.X_WC = headCameraPose();
    info.source = "tabletop-demo";

    render::CameraView view;
    view.intrinsics = info.intrinsics;
    view.X_WC = info.X_WC;
    render::Renderer renderer(info.intrinsics.width, info.intrinsics.height);

    auto translation = [](double x, double y, double z) {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.translation() = Eigen::Vector3d(x, y, z);
        return X;
    };
    const Eigen::Isometry3d X_WTable = translation(scene.table_center_xy.x(), scene.table_center_xy.y(),
                                                   scene.table_top_z - 0.5 * scene.table_size.z());
    const Eigen::Isometry3d X_WBox = translation(scene.box_center_xy.x(), scene.box_center_xy.y(),
                                                 scene.table_top_z + 0.5 * scene.box_size.z());
    const Eigen::Vector3f skin(0.86f, 0.64f, 0.52f);
    const Eigen::Vector3d block_size(0.09, 0.08, 0.035);
    const Eigen::Vector3d start_W(0.45, -0.55, scene.table_top_z + 0.12);
    const Eigen::Vector3d end_W(0.45, -0.06 - 0.5 * block_size.y() - 0.005, scene.table_top_z + 0.05);

    // An exact sensor: the Kinect's range limits and millimetre rounding, no noise.
    KinectNoiseOptions exact;
    exact.depth_noise = exact.color_noise = false;
    NoiseRng unused_rng(0);
    rgbd::RecordingWriter writer(out, info);
    const int moving_frames = std::max(1, options.frames - options.enter_frame - 4);
    for (int i = 0; i < options.frames; ++i) {
        renderer.begin(view, Eigen::Vector3f(0.55f, 0.58f, 0.62f));
        renderer.drawBoxSolid(X_WTable, scene.table_size.cast<float>(), {0.62f, 0.47f, 0.32f});
        renderer.drawBoxSolid(X_WBox, scene.box_size.cast<float>(), {0.20f, 0.35f, 0.75f});
        if (i >= options.enter_frame) {
            const double s = minimumJerk(double(i - options.enter_frame) / moving_frames);
            const Eigen::Vector3d p_W = start_W + s * (end_W - start_W);
            renderer.drawBoxSolid(translation(p_W.x(), p_W.y(), p_W.z()), block_size.cast<float>(), skin);
        }
        renderer.finish();
        rgbd::RgbdFrame frame;
        frame.index = i;
        frame.color = renderer.readColor();
        frame.depth_mm = kinectDepth(renderer.readDepth(), info.intrinsics, exact, unused_rng);
        writer.writeFrame(frame);
        if (progress && !progress(i + 1, options.frames)) return;  // the writer removes its partial folder
    }
    writer.commit();
}

}  // namespace grasp::synth
