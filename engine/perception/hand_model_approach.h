// The approach end where the camera cannot see the part of the hand that comes closest to the
// object (paper III.B's distance rule, with the recognised pre-grasp type filling in what is hidden).
//
// From above, a hand closing on a box's far side hides its thumb under its own back: the camera
// measures the back of the hand, which still descends while the thumb is already at the box, and
// the distance rule ends the approach late. The recognised type says what the hand looks like then
// (its nominal pre-shape, handpose::preGraspAngles): fitted to the hand's read points just before
// the final stage and moved back along the measured centroid track, the model says
// when its nearest part came within the contact distance. Where the hand comes nearer than the
// sensor's range, the same model gives the unread fingers their depth (refineNearRangeTrack).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "perception/observer.h"

namespace grasp::perception {

struct HandModelApproachOptions {
    ObserveOptions observe;  ///< the options the observation was made with
    /// The frames the model is fitted on: from this many before the final grasp stage ...
    int fit_from_before_final = 12;
    /// ... to this many before it (the hand has arrived pre-shaped, its fingers not yet closing).
    int fit_to_before_final = 4;
    int max_points_per_frame = 300;  ///< read hand points per fitted frame, evenly subsampled
    int mask_edge_px = 2;            ///< the hand mask's outer pixels left out of the fit
    double huber_m = 0.01;           ///< residuals beyond this count linearly (mixed edges, the wrist)
    /// The model's end replaces the distance rule's only where its nearest part, at that frame, lies
    /// this far behind what the camera sees along its ray: nearer, the camera sees that part itself
    /// (or the finger in front of it), and the measured distance is the better figure.
    double hidden_behind_m = 0.06;
    /// ... and only where the model fits the seen hand this well (RMS, read points to its surface):
    /// a model of another type (a misrecognition), or a hand its pre-shape does not take, fits worse.
    double max_fit_rms_m = 0.005;
    /// What the model measures at rest: the median over the final stage's first frames.
    int resting_frames = 8;
    /// refineNearRangeTrack: the frames the observer warns of (Observation::near_range_frames) take
    /// the model's depth where the model, moved to the frame, fits its read points this well (RMS,
    /// metres), as it must have fitted the arriving hand (fit_rms_m): a hand that no longer has the
    /// type's pre-shape (its fingers closing on the object) fits worse, and its depths would be off ...
    double near_range_max_fit_rms_m = 0.004;
    /// ... and this share of the pixels put nearer than the range meet the model.
    double near_range_min_cover = 0.7;
    /// ... those pixels including skin blobs without readings this close to them (pixels): fingers
    /// raised towards the camera, each its own blob (ObserveOptions::near_range_join_px).
    int near_range_join_px = 12;
};

/// The fitted model and the approach end it gives.
struct HandModelApproach {
    int human_type = 0;
    double scale = 1.0;      ///< hand length / 18.5 cm
    double turn_rad = 0.0;   ///< about the palm normal, from the type's nominal orientation
    bool left = false;       ///< the left hand's model fitted better than the right's
    double fit_rms_m = 0.0;  ///< read points to the model's surface, over the fitted frames
    int fitted_frames = 0;
    /// The model's distance to the object at rest: its offset (as the distance rule's hidden
    /// offset), added to the contact distance.
    double resting_distance_m = 0.0;
    /// The distance the model's approach end is judged by: the contact distance plus that offset.
    double approachThreshold(double contact_distance_m) const { return contact_distance_m + resting_distance_m; }
    int approach_end_frame = -1;  ///< the first approach frame within the threshold; -1: none
    /// How far the model's nearest part lies behind the surface the camera sees at its pixel, at
    /// approach_end_frame (0 when in front, or when the pixel has no reading).
    double nearest_behind_m = 0.0;
    Eigen::Vector3d nearest_W = Eigen::Vector3d::Zero();  ///< that part, at approach_end_frame
    bool taken = false;                                   ///< hidden enough to replace the distance rule's end
    std::vector<std::pair<int, double>> distances_m;      ///< [frame, model-object distance], every tracked frame
    /// Where the model lies at a frame: its pose's translation is this plus the frame's centroid.
    Eigen::Vector3d shift_from_centroid_W = Eigen::Vector3d::Zero();
    /// The frames whose centroid refineNearRangeTrack took from the model's depth, in order.
    std::vector<int> depth_frames;
};

/// Fits the pre-grasp model of `human_type` (1..9) to `observation` of `recording`. Nothing when
/// the observation has no final grasp stage or too few read hand points before it. Throws
/// InputError for an unreadable frame or a type outside 1..9.
std::optional<HandModelApproach> fitHandModelApproach(const rgbd::RecordingReader& recording,
                                                      const Observation& observation, int human_type,
                                                      const HandModelApproachOptions& options = {});

/// The hand nearer than the sensor's 0.5 m range: the Kinect reads its far side only, and the
/// observer guesses the rest just inside the range, centimetres too deep where fingers are raised
/// towards the camera (the centroid then lies too far along the camera ray). In each frame with
/// such pixels the model is moved (its translation, by Gauss-Newton) onto the frame's read points
/// and under the unread pixels' rays, and where it fits, those rays' first hits on its fingers and
/// thumb give their depth and the centroid is taken again; the approach line is then fitted again. Fills
/// `model.depth_frames`; returns how many frames changed. Throws InputError for an unreadable frame.
int refineNearRangeTrack(const rgbd::RecordingReader& recording, Observation& observation, HandModelApproach& model,
                         const HandModelApproachOptions& options = {});

/// What refineNearRangeTrack did, for the operator: which frames took the model's depth; "" for none.
std::string nearRangeDepthNote(const HandModelApproach& model);

/// Takes the model's approach end where it is `taken` and the operator did not choose one: moves
/// approach_end_frame, marks it as the hand model's and recomputes the approach line. Returns
/// whether the observation changed.
bool applyHandModelApproach(Observation& observation, const HandModelApproach& model,
                            const ObserveOptions& options = {});

/// All three: fits the model of the recognised type (nothing for 0, a label that is no type),
/// refines the near-range frames' track with it and takes its end where it may. Returns the model
/// for observation.json, whether taken or not.
std::optional<HandModelApproach> refineApproachEndByHandModel(const rgbd::RecordingReader& recording,
                                                              Observation& observation, int human_type,
                                                              const HandModelApproachOptions& options = {});

/// observation.json's "hand_model" field.
nlohmann::json handModelApproachToJson(const HandModelApproach& model);

}  // namespace grasp::perception
