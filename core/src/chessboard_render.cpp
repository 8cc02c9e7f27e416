#include "hm/core/chessboard_render.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <random>

namespace hm {

namespace {

constexpr int kSupersample = 4;
constexpr double kBlack = 35.0;
constexpr double kWhite = 215.0;
constexpr double kBackground = 110.0;

// Grey value of the board at board-plane point (x, y) mm.
double boardValue(const ChessboardSpec &spec, double x, double y)
{
    const double s = spec.square_mm;
    // Squares from -1 to inner_cols (inclusive) around the inner corners, one white square margin.
    const double i = std::floor(x / s);
    const double j = std::floor(y / s);
    if (i < -2 || j < -2 || i > spec.inner_cols || j > spec.inner_rows)
        return kBackground;
    if (i < -1 || j < -1 || i > spec.inner_cols - 1 || j > spec.inner_rows - 1)
        return kWhite; // margin
    return (int(i + j) % 2 == 0) ? kBlack : kWhite;
}

} // namespace

std::vector<cv::Mat> renderChessboardViews(const CameraModel &camera,
                                           const std::vector<Eigen::Isometry3d> &camera_from_board,
                                           const ChessboardSpec &spec, double blur_sigma_px,
                                           double noise_sigma_grey, std::uint64_t seed)
{
    const Intrinsics &in = camera.intrinsics();
    // Normalised ideal coordinates of the pixel grid at sub-sample resolution, once for all poses:
    // undistortion is the expensive part and does not depend on the board.
    const int W = in.width * kSupersample;
    const int H = in.height * kSupersample;
    std::vector<Eigen::Vector2f> rays(std::size_t(W) * std::size_t(H));
    std::vector<bool> valid(rays.size(), true);
    for (int y = 0; y < H; ++y) {
        for (int x = 0; x < W; ++x) {
            const Eigen::Vector2d px(-0.5 + (x + 0.5) / kSupersample, -0.5 + (y + 0.5) / kSupersample);
            auto ideal = camera.undistort(px);
            const std::size_t k = std::size_t(y) * std::size_t(W) + std::size_t(x);
            if (!ideal) {
                valid[k] = false;
                continue;
            }
            rays[k] = Eigen::Vector2f(float((ideal->x() - in.u0) / in.fx),
                                      float((ideal->y() - in.v0) / in.fy));
        }
    }
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::vector<cv::Mat> out;
    for (const Eigen::Isometry3d &T : camera_from_board) {
        const Eigen::Isometry3d board_from_camera = T.inverse();
        const Eigen::Vector3d o = board_from_camera.translation();
        const Eigen::Matrix3d R = board_from_camera.linear();
        cv::Mat img(in.height, in.width, CV_64F, cv::Scalar(0));
        for (int y = 0; y < H; ++y) {
            for (int x = 0; x < W; ++x) {
                const std::size_t k = std::size_t(y) * std::size_t(W) + std::size_t(x);
                double value = kBackground;
                if (valid[k]) {
                    const Eigen::Vector3d d = R * Eigen::Vector3d(rays[k].x(), rays[k].y(), 1.0);
                    if (std::abs(d.z()) > 1e-12) {
                        const double t = -o.z() / d.z();
                        if (t > 0.0) {
                            const Eigen::Vector3d p = o + t * d;
                            value = boardValue(spec, p.x(), p.y());
                        }
                    }
                }
                img.at<double>(y / kSupersample, x / kSupersample) += value;
            }
        }
        img /= double(kSupersample * kSupersample);
        if (blur_sigma_px > 0.0)
            cv::GaussianBlur(img, img, cv::Size(0, 0), blur_sigma_px);
        cv::Mat grey(in.height, in.width, CV_8UC1);
        for (int y = 0; y < in.height; ++y)
            for (int x = 0; x < in.width; ++x)
                grey.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(
                    img.at<double>(y, x) + noise_sigma_grey * noise(rng));
        out.push_back(grey);
    }
    return out;
}

std::vector<Eigen::Isometry3d> chessboardPoses(const CameraModel &camera,
                                               const ChessboardSpec &spec, int count,
                                               std::uint64_t seed)
{
    const Intrinsics &in = camera.intrinsics();
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> uni(-1.0, 1.0);
    const double bw = (spec.inner_cols - 1) * spec.square_mm;
    const double bh = (spec.inner_rows - 1) * spec.square_mm;
    std::vector<Eigen::Isometry3d> poses;
    // Targets cycle through the centre, the edges and the corners of the image.
    const double fu[9] = {0, -0.55, 0.55, -0.55, 0.55, 0, 0, -0.55, 0.55};
    const double fv[9] = {0, -0.5, -0.5, 0.5, 0.5, -0.5, 0.5, 0, 0};
    for (int attempt = 0; int(poses.size()) < count && attempt < 100 * count; ++attempt) {
        const int slot = int(poses.size()) % 9;
        const double depth = 750.0 + 100.0 * uni(rng);
        const double tx = fu[slot] * 0.5 * in.width / in.fx * depth + 20.0 * uni(rng);
        const double ty = fv[slot] * 0.5 * in.height / in.fy * depth + 20.0 * uni(rng);
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = (Eigen::AngleAxisd(0.6 * uni(rng), Eigen::Vector3d::UnitX()) *
                      Eigen::AngleAxisd(0.6 * uni(rng), Eigen::Vector3d::UnitY()) *
                      Eigen::AngleAxisd(0.3 * uni(rng), Eigen::Vector3d::UnitZ()))
                         .toRotationMatrix();
        T.translation() = Eigen::Vector3d(tx, ty, depth) - T.linear() * Eigen::Vector3d(0.5 * bw, 0.5 * bh, 0.0);
        bool inside = true;
        for (int j = -1; j <= spec.inner_rows && inside; ++j) {
            for (int i = -1; i <= spec.inner_cols && inside; ++i) {
                auto px = camera.project(T * Eigen::Vector3d(i * spec.square_mm, j * spec.square_mm, 0.0));
                inside = px && px->x() > 8 && px->y() > 8 && px->x() < in.width - 9 &&
                         px->y() < in.height - 9;
            }
        }
        if (inside)
            poses.push_back(T);
    }
    return poses;
}

Result<OpenCvCalibration> calibrateWithOpenCv(const std::vector<cv::Mat> &views,
                                              const ChessboardSpec &spec, cv::Size image_size)
{
    std::vector<std::vector<cv::Point3f>> object;
    std::vector<std::vector<cv::Point2f>> image;
    std::vector<cv::Point3f> board;
    for (int j = 0; j < spec.inner_rows; ++j)
        for (int i = 0; i < spec.inner_cols; ++i)
            board.emplace_back(float(i * spec.square_mm), float(j * spec.square_mm), 0.0f);
    for (const cv::Mat &v : views) {
        std::vector<cv::Point2f> corners;
        if (!cv::findChessboardCorners(v, cv::Size(spec.inner_cols, spec.inner_rows), corners,
                                       cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE))
            continue;
        cv::cornerSubPix(v, corners, cv::Size(5, 5), cv::Size(-1, -1),
                         cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
        object.push_back(board);
        image.push_back(corners);
    }
    if (object.size() < 5)
        return makeError("OpenCV chessboard calibration: the pattern was found in only " +
                         std::to_string(object.size()) + " views, at least 5 are needed");
    OpenCvCalibration c;
    std::vector<cv::Mat> rvecs, tvecs;
    c.camera_matrix = cv::Mat::eye(3, 3, CV_64F);
    c.distortion_coefficients = cv::Mat::zeros(1, 5, CV_64F);
    c.reprojection_rms_px = cv::calibrateCamera(object, image, image_size, c.camera_matrix,
                                                c.distortion_coefficients, rvecs, tvecs);
    c.views = int(object.size());
    return c;
}

FieldErrorOpenCv openCvFieldError(const OpenCvCalibration &calibration, const CameraModel &truth,
                                  int grid_step_px)
{
    FieldErrorOpenCv e;
    const Intrinsics &in = truth.intrinsics();
    std::vector<cv::Point2d> pts;
    for (int v = 0; v <= in.height - 1; v += grid_step_px)
        for (int u = 0; u <= in.width - 1; u += grid_step_px)
            pts.emplace_back(u, v);
    std::vector<cv::Point2d> ideal;
    // Iterative undistortion to the same camera matrix gives OpenCV's ideal pixel.
    cv::undistortPoints(pts, ideal, calibration.camera_matrix, calibration.distortion_coefficients,
                        cv::noArray(), calibration.camera_matrix,
                        cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-12));
    double sum = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const Eigen::Vector2d px(pts[i].x, pts[i].y);
        auto t = truth.undistort(px);
        if (!t)
            continue;
        const Eigen::Vector2d fo(pts[i].x - ideal[i].x, pts[i].y - ideal[i].y);
        const double d = (fo - (px - *t)).norm();
        sum += d * d;
        e.max_px = std::max(e.max_px, d);
        ++n;
    }
    e.rms_px = n > 0 ? std::sqrt(sum / n) : 0.0;
    return e;
}

} // namespace hm
