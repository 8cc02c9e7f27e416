#pragma once

#include "hm/core/camera_model.h"
#include "hm/core/result.h"

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <vector>

namespace hm {

/// A planar chessboard: inner corners cols x rows, squares square_mm wide, a white margin of one
/// square around the pattern. Board frame: origin at the first inner corner, x along the columns,
/// y along the rows, z into the board.
struct ChessboardSpec {
    int inner_cols = 9;
    int inner_rows = 6;
    double square_mm = 25.0;
};

/// Renders chessboard views through a camera (distortion included, as the simulated robot's
/// camera sees them): per pixel 4x4 samples, each undistorted and intersected with the board
/// plane, then the truth's blur and noise. Grey image CV_8UC1 per pose (T_camera_board).
std::vector<cv::Mat> renderChessboardViews(const CameraModel &camera,
                                           const std::vector<Eigen::Isometry3d> &camera_from_board,
                                           const ChessboardSpec &spec, double blur_sigma_px,
                                           double noise_sigma_grey, std::uint64_t seed);

/// Board poses a careful user would take: the board over the centre, the edges and the corners
/// of the image, tilted up to about 35 degrees, every inner corner well inside the image.
std::vector<Eigen::Isometry3d> chessboardPoses(const CameraModel &camera,
                                               const ChessboardSpec &spec, int count,
                                               std::uint64_t seed);

/// cv::calibrateCamera (k1, k2, p1, p2, k3) on rendered chessboard views: the reference peer.
struct OpenCvCalibration {
    cv::Mat camera_matrix;           ///< 3x3 CV_64F
    cv::Mat distortion_coefficients; ///< 1x5 CV_64F
    double reprojection_rms_px = 0.0;
    int views = 0;                   ///< views in which the pattern was found
};

Result<OpenCvCalibration> calibrateWithOpenCv(const std::vector<cv::Mat> &views,
                                              const ChessboardSpec &spec, cv::Size image_size);

/// Distortion field error (distorted - ideal, px) of an OpenCV calibration against a camera,
/// RMS and max over a grid of the whole image.
struct FieldErrorOpenCv {
    double rms_px = 0.0;
    double max_px = 0.0;
};
FieldErrorOpenCv openCvFieldError(const OpenCvCalibration &calibration, const CameraModel &truth,
                                  int grid_step_px = 16);

} // namespace hm
