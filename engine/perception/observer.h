// Observation of a demonstration (paper III.B and III.D): the hand in every frame (what differs
// from the reference and is skin), its centroid track in W, the end of the approach stage, the final
// grasp stage and the contact candidates.
#pragma once

#include <array>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "perception/scene_model.h"

namespace grasp::perception {

struct ObserveOptions {
    SceneModelOptions scene;
    std::optional<int> reference_frame;  ///< unset: chooseReferenceFrame
    /// Set: the operator's approach end, taken instead of the hand-object distance rule (where the
    /// part of the hand that comes closest is hidden from the camera, the rule ends it late). It must
    /// show the hand and come no later than the final grasp stage's first frame.
    std::optional<int> approach_end_frame;
    double hand_min_height_m = 0.012;  ///< hand points lie at least this high above the table
    int min_blob_pixels = 40;          ///< smaller skin blobs are rejected
    int min_hand_pixels = 150;         ///< fewer hand pixels in all: no hand in this frame
    /// Skin under the rule's chroma but otherwise skin, this many pixels out from the hand at most,
    /// joins it (shaded skin at its edge); 0: off.
    int shaded_skin_grow_px = 1;
    double shaded_skin_chroma_min = 16.0;  ///< the chroma (8-bit max - min) such skin needs; the rule's is 32
    int min_read_pixels = 10;              ///< a blob needs this many pixels with a depth reading
    int fill_margin_px = 60;               ///< skin without a reading is looked for this far around those with one
    /// ... and that far again, up to this many times, on a side where at least fill_grow_min_pixels
    /// of it lie within 2 pixels of the box's edge.
    int fill_grow_steps = 4;
    int fill_grow_min_pixels = 10;
    double blob_join_m = 0.15;  ///< blobs whose centroid is this close to the largest one's join it
    /// Skin without a reading more than deep_unread_px (L1) from any with one, whose nearest reading
    /// is within near_range_band_m of the sensor's minimum range, is taken as nearer than that range
    /// (1 cm inside it) rather than at its neighbour's depth.
    double sensor_min_range_m = 0.5;  ///< the Kinect's (virtual-kinect.md)
    double near_range_band_m = 0.10;
    int deep_unread_px = 4;
    /// A skin blob without readings this close (pixels) to skin put nearer than the range is taken
    /// as nearer than the range too; 0: dropped, as the track does (with only a guessed depth, such
    /// blobs, fingers raised towards the camera, can move its centroid and approach end the wrong
    /// way). The hand model's near-range depth joins them (HandModelApproachOptions::near_range_join_px).
    int near_range_join_px = 0;
    /// In the frames the operator is warned of (near_range_warn_share, near_range_warn_frames), that
    /// skin is placed by the hand's depth profile (perception/near_range_depth.h) instead, where that
    /// puts it nearer: the profile is that of the frame with the largest share of own readings among
    /// the others, which must be at least this.
    double near_range_profile_min_read = 0.6;
    /// Hand/forearm separation: when the skin region is longer than this along its main axis (a bare
    /// forearm), only the part within this length of its end nearest the object is kept. Metres.
    double max_hand_length_m = 0.24;
    double contact_distance_m = 0.02;  ///< the approach ends when hand and object come this close
    /// How far behind its seen side the hand's hidden side lies, where the hand covers the object:
    /// about a finger's thickness (1.6-2 cm for adults; the palm is some 2.5 cm).
    double hand_thickness_m = 0.018;
    /// At most this much of the resting hand's distance to the object is taken for the part of the
    /// hand the camera cannot see (observeRecording's approach end).
    double max_hidden_offset_m = 0.03;
    double still_speed_mps = 0.06;          ///< the centroid moving slower than this is "still"
    int still_baseline_frames = 3;          ///< the speed is measured over this many frames
    int still_frames = 4;                   ///< the final grasp stage is at least this many still frames
    int contact_window = 8;                 ///< candidates are judged over the stage's last frames
    double contact_stable_fraction = 0.75;  ///< hidden in at least this fraction of them
    /// Where the hand hides no object point, the candidates are the object points within this of the
    /// nearest one's distance to the hand, in that fraction of them; 0: none then.
    double nearest_contact_band_m = 0.005;
    /// ... and within this of the object point nearest the hand (about a fingertip's width).
    double nearest_contact_patch_m = 0.02;
    int hidden_near_px = 4;           ///< a missing reading this close to something in front counts as hidden
    int colour_change = 30;           ///< ... where the colour differs from the reference's by more (sum over B, G, R)
    int max_distance_queries = 3000;  ///< hand points sent to the kd-tree per frame, at most
    /// A frame whose hand has fewer own readings than this share of the resting hand's (the final
    /// stage's median read fraction) is a guess: the approach does not end on it and the approach
    /// line does not use it (a hand nearer than the sensor's minimum range shows only its far edge).
    double reliable_read_share = 0.5;
    /// A frame whose hand has at least this share of its pixels put nearer than the sensor's range
    /// (HandObservation::near_range_fraction) is one the operator is warned of (Observation::near_range_warning).
    double near_range_warn_share = 0.25;
    /// ... when there are at least this many such frames (in one frame, dropout can look the same).
    int near_range_warn_frames = 3;
    /// Fewer reliable frames than this in the approach stage: the approach line takes the reliable
    /// frames after it too, up to the final stage (the hand still settles along its approach).
    int min_line_frames = 6;
    /// A frame whose hand is at the edge of the view and shows less than this share of the resting
    /// hand's area is partly out of view: the approach line leaves it out.
    double full_view_area_share = 0.5;
    int view_edge_px = 8;
};

/// One frame's hand.
struct HandObservation {
    int frame = 0;
    bool seen = false;
    int pixels = 0;  ///< hand pixels kept
    /// The share of them with a depth reading of their own (the rest took a neighbour's): low when
    /// the hand is nearer than the sensor's minimum range, and its centroid is then only a guess.
    double read_fraction = 1.0;
    /// The share of them put nearer than the sensor's minimum range (skin without readings deep
    /// inside, next to near ones): the hand came too near the camera, and their depth is a guess.
    double near_range_fraction = 0.0;
    /// Set (> 0): the depth those pixels were given by the hand's depth profile (observeRecording),
    /// not just inside the range. Camera z, metres.
    double near_range_depth_m = 0.0;
    /// The hand's visible area (each pixel's footprint at its depth), perspective aside the same
    /// wherever the hand is: much smaller than at rest, the hand is partly out of view.
    double area_m2 = 0.0;
    bool at_view_edge = false;  ///< some of it within ObserveOptions::view_edge_px of the image's border
    Eigen::Vector3d centroid_W = Eigen::Vector3d::Zero();
    double object_distance_m = std::numeric_limits<double>::infinity();  ///< closest hand-object distance
};

/// Where FrameObserver::observe's time goes, step by step, summed over the frames observed since
/// profiling was enabled (for grasp-bench's per-step figures).
struct FrameObserverProfile {
    enum Step {
        ReadSkin,
        UnreadSkin,
        ShadedSkin,
        Blobs,
        UnreadDepth,
        HandBlobs,
        Forearm,
        HandFigures,
        Distance,
        Hidden,
        kSteps
    };
    static const char* stepName(int step);
    std::array<double, kSteps> seconds{};  ///< per step, summed
    int frames = 0;
};

/// The per-frame detector over a scene model; the kd-tree on the object points is built once here.
class FrameObserver {
public:
    FrameObserver(const SceneModel& scene, const ObserveOptions& options);
    ~FrameObserver();
    FrameObserver(const FrameObserver&) = delete;
    FrameObserver& operator=(const FrameObserver&) = delete;

    /// Finds the hand in `frame`. With `hidden`, also marks each reference object point (in
    /// scene.object_pixels order, then scene.object_low_pixels) that is hidden now (1) or not (0).
    /// Throws InputError when the frame's images are not of the recording's size and type. With
    /// `near_range_depth_m` (> 0), the skin put nearer than the sensor's range takes that depth
    /// (HandObservation::near_range_depth_m).
    HandObservation observe(const rgbd::RgbdFrame& frame, std::vector<std::uint8_t>* hidden = nullptr,
                            double near_range_depth_m = 0.0);
    /// Marks each reference object point (scene.object_pixels, then object_low_pixels) that `frame`
    /// hides (1) or not (0), with the hand mask of the last observe() call, which must have been on `frame`.
    void markHidden(const rgbd::RgbdFrame& frame, std::vector<std::uint8_t>& hidden);
    /// The hand mask of the last observe() call (CV_8UC1, 255 = hand).
    const cv::Mat& handMask() const { return mask_; }
    /// Where a hand pixel's depth came from.
    enum class Depth : std::uint8_t {
        Reading,    ///< its own
        Neighbour,  ///< the nearest pixel's with a reading
        NearRange,  ///< nearer than the sensor's minimum range: just inside it, or observe()'s near_range_depth_m
    };
    /// The last observe() call's hand pixels (v * width + u), their points in W and where each
    /// point's depth came from, in the same order.
    const std::vector<int>& handPixels() const;
    const std::vector<Eigen::Vector3f>& handPointsW() const;
    const std::vector<Depth>& handPixelDepths() const;

    /// Times each step of observe() from now on (a clock read per step), or stops doing so.
    void enableProfile(bool on);
    const FrameObserverProfile& profile() const;

private:
    struct Impl;
    const SceneModel& scene_;
    ObserveOptions options_;
    cv::Mat mask_;  // before impl_, which holds a reference to it
    std::unique_ptr<Impl> impl_;
};

enum class ObservationStatus {
    Ok,
    NoHandSeen,    ///< no frame shows a hand
    NeverReached,  ///< the hand never came within contact_distance_m of the object
    NeverStill,    ///< it reached the object but never rested there
};

struct Observation {
    ObservationStatus status = ObservationStatus::Ok;
    std::string message;  ///< the one line that says why there is no result
    std::string recording;
    int frame_count = 0;
    int reference_frame = 0;
    int approach_end_frame = -1;
    bool approach_end_by_operator = false;  ///< ObserveOptions::approach_end_frame, not the distance rule
    /// Taken from the recognised type's hand model (perception/hand_model_approach.h), where the
    /// camera cannot see the hand's part nearest the object.
    bool approach_end_by_hand_model = false;
    double hidden_offset_m = 0.0;      ///< added to the approach end's threshold: the unseen part of the resting hand
    double contact_distance_m = 0.02;  ///< ObserveOptions::contact_distance_m the approach end was judged by
    /// A frame whose hand has a smaller share of its own readings is a guess (ObserveOptions::
    /// reliable_read_share of the resting hand's): the approach does not end on it, nor does its line use it.
    double min_reliable_read_fraction = 0.0;
    /// The distance the approach end is judged by: the contact distance plus the hidden offset.
    double approachThreshold() const { return contact_distance_m + hidden_offset_m; }
    /// Whether frame `h`'s distance is a measurement rather than a guess (min_reliable_read_fraction).
    bool reliable(const HandObservation& h) const { return h.read_fraction >= min_reliable_read_fraction; }
    int final_begin = -1, final_end = -1;  ///< the final grasp stage, frames (inclusive)
    std::vector<HandObservation> track;    ///< frames with a hand, in order
    /// Frames whose hand came nearer than the sensor's minimum range (ObserveOptions::
    /// near_range_warn_share): their track and distance rest on a guessed depth.
    std::vector<int> near_range_frames;
    /// The frame whose hand's depth profile placed their unread skin (ObserveOptions::
    /// near_range_profile_min_read); -1 when none did.
    int near_range_profile_frame = -1;
    /// What the operator should know of them: which frames, and what to do (show the grasp further
    /// from the camera); "" when there are fewer than ObserveOptions::near_range_warn_frames.
    std::string near_range_warning;
    std::string approach_group;  ///< "x", "y" or "z" from the track's chord; "" when unknown
    /// The frames the approach line is fitted to (and the group's chord taken over): the approach
    /// stage's reliable frames (ObserveOptions::reliable_read_share) whose hand is in full view
    /// (ObserveOptions::full_view_area_share), in order.
    std::vector<int> approach_line_frames;
    /// Fewer reliable frames in the approach stage than ObserveOptions::min_line_frames: the
    /// approach line is a guess (paper-mode mapping then takes the recognised type's axis).
    bool approach_track_unreliable = false;
    int contact_count = 0;
    /// The hand hid none of the object's points: the candidates are those nearest the resting hand
    /// (ObserveOptions::nearest_contact_band_m), not the paper's hidden ones.
    bool contacts_nearest_hand = false;
    Eigen::Vector3d contact_min_W = Eigen::Vector3d::Zero(), contact_max_W = Eigen::Vector3d::Zero();
    Plane table_W;
    Eigen::Vector3d object_min_W = Eigen::Vector3d::Zero(), object_max_W = Eigen::Vector3d::Zero();
    int object_points = 0;
};

/// Observes a whole recording, one frame at a time. Throws InputError for bad input (unreadable
/// frames, no reference frame, no table or object); an expected "no result" is in `status`.
Observation observeRecording(const rgbd::RecordingReader& recording, const ObserveOptions& options = {},
                             const rgbd::ProgressFn& progress = {});
/// The same, reading the recording folder at `recording`.
Observation observeRecording(const std::filesystem::path& recording, const ObserveOptions& options = {},
                             const rgbd::ProgressFn& progress = {});

/// Fills approach_line_frames, approach_track_unreliable and approach_group from the track, the
/// final stage and approach_end_frame (after observeRecording, again when the approach end moves).
void fillApproachLine(Observation& observation, const ObserveOptions& options = {});

/// observation.json (interfaces.md); recognition, roi and hlac stay null until the hand-pose step.
nlohmann::json observationToJson(const Observation& observation);

/// "no hand seen", "hand never reached the object", ... ("ok" for Ok).
std::string statusName(ObservationStatus status);

}  // namespace grasp::perception
