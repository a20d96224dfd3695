// The camera's pose in W (X_WC) from a calibration board: ArUco markers (DICT_4X4_50) lying at poses
// in W that a board file gives. The markers' corners in the recording's hand-free frames give a PnP
// pose; the registered depth inside the markers then pulls it onto the markers' planes (the table's,
// for a board lying on it): one least-squares fit of the corners' reprojection and the depth points'
// distances to their marker's plane, each weighted by its own noise. Depth pins the tilt and the
// height, which the corners of a board seen from 1 m fix least well.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "rgbd/recording.h"

namespace grasp::perception {

/// One printed marker of a board. M follows OpenCV: origin at the centre of the black square, x to
/// the right and y up in the marker image, z out of the printed face.
struct BoardMarker {
    int id = -1;          ///< DICT_4X4_50, 0..49
    double size_m = 0.0;  ///< side of the black square
    Eigen::Isometry3d X_WM = Eigen::Isometry3d::Identity();
};

/// A board file (format "grasp-studio-board", version 1): {name, markers: [{id, size_m, X_WM}]}.
struct CalibrationBoard {
    std::string name;
    std::vector<BoardMarker> markers;
};

/// Throws InputError naming the file and field: not a board, an id outside DICT_4X4_50 or given
/// twice, a size outside (0, 1) m, a pose that is not one.
CalibrationBoard loadCalibrationBoard(const std::filesystem::path& file);
nlohmann::json calibrationBoardToJson(const CalibrationBoard& board);

struct CalibrationOptions {
    int first_frame = 0;
    int max_frames = 10;               ///< hand-free frames at the start, the board in full view
    bool depth_refinement = true;      ///< pull the pose onto the markers' planes with the depth
    double corner_sigma_px = 0.3;      ///< a refined ArUco corner's noise
    int depth_border_px = 3;           ///< depth this close to a marker's edge is left out (mixed pixels)
    double outlier_sigmas = 3.0;       ///< depth points further from their plane are dropped after a first fit
    double max_marker_px = 1.0;        ///< a marker whose corners fit the others' pose worse leaves the fit
    double max_reprojection_px = 2.0;  ///< a worse fit is refused: the board file does not match the scene
};

struct CameraCalibration {
    Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d X_WC_corners = Eigen::Isometry3d::Identity();  ///< from the corners alone (PnP)
    std::vector<int> markers_used;                                   ///< board ids seen, ascending
    std::vector<int> markers_missing;                                ///< board ids not seen whole in any frame
    std::vector<int> markers_rejected;  ///< seen, but their corners disagreed with the others' pose
    int frames_used = 0;
    double reprojection_px = 0.0;  ///< RMS of the corners under X_WC
    int depth_points = 0;          ///< depth points in the final fit (0 without the refinement)
    double plane_rms_mm = 0.0;     ///< RMS distance of those points from their marker's plane
    double depth_shift_mm = 0.0;   ///< how far the depth moved the camera from the corners' pose
    double depth_turn_deg = 0.0;   ///< and turned it
};

/// Calibrates from frames first_frame .. first_frame + max_frames - 1 of `recording` (which need no
/// X_WC). Throws InputError naming the recording when no board marker is seen (listing the ids that
/// were), or the fit stays worse than max_reprojection_px.
CameraCalibration calibrateCamera(const rgbd::RecordingReader& recording, const CalibrationBoard& board,
                                  const CalibrationOptions& options = {});

/// {format "grasp-studio-calibration", version, board, X_WC, X_WC_corners, markers_used,
/// markers_missing, markers_rejected, frames_used, reprojection_px, depth {refined, points, plane_rms_mm, shift_mm, turn_deg}}.
nlohmann::json calibrationToJson(const CameraCalibration& c, const std::string& board_file, bool depth_refined);

/// Writes X_WC into the recording's recording.json (atomically, every other field kept) and the
/// calibration's account beside it (calibration.json). Throws InputError naming the file.
void writeCalibration(const std::filesystem::path& recording, const CameraCalibration& c, const std::string& board_file,
                      bool depth_refined);

}  // namespace grasp::perception
