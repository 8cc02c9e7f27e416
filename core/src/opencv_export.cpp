#include "hm/core/opencv_export.h"

#include "hm/core/radial_fit.h"

#include <Eigen/Dense>
#include <opencv2/core.hpp>

#include <cmath>
#include <vector>

namespace hm {

Result<BrownApproximation> nearestBrown(const CameraModel &camera)
{
    const Intrinsics &in = camera.intrinsics();
    if (camera.distortion().model == DistortionModel::Brown ||
        camera.distortion().model == DistortionModel::None) {
        BrownApproximation a;
        a.brown = camera.distortion().model == DistortionModel::None
                      ? Distortion::brown(0, 0, 0)
                      : camera.distortion();
        return a;
    }
    // distorted - ideal = (ideal - c) (k1 r^2 + k2 r^4 + k3 r^6): linear in k over ideal points.
    std::vector<Eigen::Vector3d> rows;
    std::vector<double> rhs;
    constexpr int kStep = 8;
    for (int v = 0; v < in.height; v += kStep) {
        for (int u = 0; u < in.width; u += kStep) {
            const Eigen::Vector2d px(u, v);
            auto ideal = camera.undistort(px);
            if (!ideal)
                return makeError("OpenCV export: the lens model cannot be inverted at pixel (" +
                                 std::to_string(u) + ", " + std::to_string(v) + ")");
            const double x = (ideal->x() - in.u0) / in.fx;
            const double y = (ideal->y() - in.v0) / in.fy;
            const double r2 = x * x + y * y;
            const Eigen::Vector3d pw(r2, r2 * r2, r2 * r2 * r2);
            rows.push_back((ideal->x() - in.u0) * pw);
            rhs.push_back(px.x() - ideal->x());
            rows.push_back((ideal->y() - in.v0) * pw);
            rhs.push_back(px.y() - ideal->y());
        }
    }
    Eigen::MatrixXd A(long(rows.size()), 3);
    Eigen::VectorXd b(long(rows.size()));
    for (std::size_t i = 0; i < rows.size(); ++i) {
        A.row(long(i)) = rows[i].transpose();
        b[long(i)] = rhs[i];
    }
    const Eigen::Vector3d k = A.colPivHouseholderQr().solve(b);
    BrownApproximation a;
    a.brown = Distortion::brown(k[0], k[1], k[2]);
    const FieldError e = distortionFieldError(CameraModel(in, a.brown), camera, kStep);
    a.rms_px = e.rms_px;
    a.max_px = e.max_px;
    return a;
}

Status writeOpenCvCalibration(const std::string &path, const CameraModel &camera)
{
    auto brown = nearestBrown(camera);
    if (!brown)
        return brown.error();
    const Intrinsics &in = camera.intrinsics();
    try {
        cv::FileStorage fs(path, cv::FileStorage::WRITE);
        if (!fs.isOpened())
            return makeError(path + ": cannot open for writing");
        const cv::Mat K = (cv::Mat_<double>(3, 3) << in.fx, 0, in.u0, 0, in.fy, in.v0, 0, 0, 1);
        const Distortion &d = brown->brown;
        const cv::Mat D = (cv::Mat_<double>(1, 5) << d.k_u[0], d.k_u[1], 0.0, 0.0, d.k_u[2]);
        fs << "image_width" << in.width;
        fs << "image_height" << in.height;
        fs << "camera_matrix" << K;
        fs << "distortion_coefficients" << D;
        fs << "source_model" << toString(camera.distortion().model);
        // OpenCV's model has one radial polynomial for both axes; the paper's per-axis model does
        // not fit it exactly, so say how far the exported camera is from the calibrated one.
        fs << "brown_approximation_rms_px" << brown->rms_px;
        fs << "brown_approximation_max_px" << brown->max_px;
        fs.release();
    } catch (const cv::Exception &e) {
        return makeError(path + ": " + e.what());
    }
    return Status::success();
}

} // namespace hm
