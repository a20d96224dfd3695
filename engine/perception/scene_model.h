// The scene model of a recording: its reference frame (object only, no hand), the table plane and
// the object standing on it, in W, plus what the per-frame hand detector compares against.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "perception/segmentation.h"
#include "perception/skin.h"
#include "project/project.h"
#include "rgbd/recording.h"

namespace grasp::perception {

struct SceneModelOptions {
    project::WorkArea work_area;  ///< W; the project's setting (project.h gives the default)
    /// The table fit and object clusters; the crop, the viewpoint and the plane's axis (z_W) are set
    /// from the work area and the camera pose.
    SegmentOptions segment;
    int reference_frames = 5;             ///< the reference depth is the per-pixel median of this many frames
    int search_frames = 60;               ///< the automatic choice looks at most this far into the recording
    double max_changed_fraction = 0.003;  ///< a stable frame changes at most this fraction of pixels
    int max_skin_pixels = 2000;           ///< a frame with more skin pixels in the work area shows a hand
        ///< (wood and a reddish object let a thousand through; a hand at 0.7 m is 3-5 thousand)
    SkinRule skin;
    double change_k_sigma = 3.0;     ///< depthChangeThreshold's k (kinect_noise.h)
    double change_margin_m = 0.002;  ///< depthChangeThreshold's margin
    double hidden_step_m = 0.004;    ///< object_hidden_W's spacing
    /// object_points_W average the reference depth over this radius (pixels) on the same surface
    /// (readings within smooth_band_m of the pixel's own); 0 keeps each pixel's own reading.
    int object_smooth_radius_px = 2;
    double object_smooth_band_m = 0.005;
    /// object_low_pixels stand at least this many times the reference's depth noise (kinectSigmaZ
    /// plus half a quantisation step) above the table; 0: none are taken.
    double low_surface_k_sigma = 3.0;
};

struct SceneModel {
    rgbd::RecordingInfo info;
    int reference_frame = 0;  ///< the first of the frames the reference was made of
    int reference_frame_count = 0;
    cv::Mat reference_depth_mm;  ///< CV_16UC1 median depth, 0 = no reading
    /// CV_16UC1: a reading below this value (mm) is in front of the reference; 0 where the reference
    /// has no reading (any reading there is new).
    cv::Mat front_limit_mm;
    /// CV_8UC1, 255 where any reference frame (or a neighbour pixel) is skin-coloured: a skin pixel
    /// there is not evidence of the hand unless its depth says so.
    cv::Mat reference_skin;
    cv::Mat reference_color;  ///< CV_8UC3, the first reference frame's colour; empty when it has none
    Plane table_W;            ///< normal up (towards the camera)
    int table_inliers = 0;
    int work_area_points = 0;
    std::vector<ObjectCluster> objects;            ///< in W, largest first
    std::vector<int> object_pixels;                ///< v * width + u of every object point in the reference
    std::vector<Eigen::Vector3f> object_points_W;  ///< same order
    /// Samples of the space under the object's seen surface, down to the table, that the object
    /// itself hides from the camera: a box's far sides, a bottle's back. What stands on a table
    /// fills it (a handle's arch aside), and a hand closing on those sides comes closest there.
    std::vector<Eigen::Vector3f> object_hidden_W;
    /// The object's low surface: reference points inside an object's outline in the image (its
    /// pixels' convex hull) that stand clear of the table's noise but under the segmentation's
    /// object_min_height_m, such as a dish's floor 9 mm up. The hand's distance leaves them out,
    /// as the table's noise band swallows such heights elsewhere; the hand hiding them is a contact.
    std::vector<int> object_low_pixels;
    std::vector<Eigen::Vector3f> object_low_points_W;  ///< same order, smoothed as object_points_W
    Eigen::Vector3d object_min_W = Eigen::Vector3d::Zero(), object_max_W = Eigen::Vector3d::Zero();
};

/// Watches a recording's first frames while it is recorded, frame by frame (nothing kept but the
/// first frame's depth): how many stay still from the start, each within max_changed_fraction of the
/// first frame's depth and, where the camera's pose is known, without a hand's skin in the work area.
/// observe takes its reference from such frames; the operator keeps the hand out for the first second.
class StillStartWatch {
public:
    StillStartWatch(const rgbd::RecordingInfo& info, const SceneModelOptions& options = {});
    /// Takes the next frame; false once the still start has ended (later frames change nothing).
    bool add(const rgbd::RgbdFrame& frame);
    int stillFrames() const { return still_; }
    /// The frame that ended the still start, and why; -1 while none has.
    int endFrame() const { return end_frame_; }
    const std::string& endReason() const { return end_reason_; }

private:
    rgbd::RecordingInfo info_;
    SceneModelOptions options_;
    cv::Mat first_depth_;
    int still_ = 0, end_frame_ = -1;
    std::string end_reason_;
};

/// The first frame that starts `reference_frames` consecutive stable frames with no skin in the
/// work area. Throws InputError naming the recording when there is none within search_frames.
int chooseReferenceFrame(const rgbd::RecordingReader& reader, const SceneModelOptions& options);

/// Builds the model from frames reference_frame .. reference_frame + reference_frames - 1 (fewer at
/// the end of the recording). Throws InputError naming the recording and frame when the frame is out
/// of range, the depth holds no reading inside the work area, no table plane or no object is found.
SceneModel buildSceneModel(const rgbd::RecordingReader& reader, int reference_frame, const SceneModelOptions& options);

/// The same from frames in memory (`where` names them in errors).
SceneModel buildSceneModel(const std::vector<rgbd::RgbdFrame>& frames, const rgbd::RecordingInfo& info,
                           const SceneModelOptions& options, const std::string& where);

/// Checks that a recording's geometry is usable (finite pose, positive focal lengths); throws
/// InputError naming `where`.
void checkRecordingGeometry(const rgbd::RecordingInfo& info, const std::string& where);

}  // namespace grasp::perception
