#pragma once
// The small plotting kit of hm_core's figures (profile, distortion, history): a data-to-pixel
// mapping and labelled, gridded axes drawn with OpenCV.
#include <opencv2/core/mat.hpp>

#include <string>

namespace hm::plot {

struct Axes {
    cv::Rect area;
    double x0, x1, y0, y1;
    cv::Point map(double x, double y) const;
};

/// Grid lines every xstep / ystep with their values, the frame, a title above and axis labels.
void drawAxes(cv::Mat &img, const Axes &a, const std::string &title, const std::string &xlabel,
              const std::string &ylabel, double xstep, double ystep);

/// A tick step of 1, 2 or 5 times a power of ten giving about `ticks` intervals over the span.
double niceStep(double span, int ticks = 6);

/// Text at a point, in the figures' font.
void label(cv::Mat &img, const std::string &text, cv::Point at, const cv::Scalar &colour,
           double scale = 0.45);

} // namespace hm::plot
