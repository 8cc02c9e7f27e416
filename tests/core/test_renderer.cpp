#include "hm/core/field_model.h"
#include "hm/core/renderer.h"
#include "hm/core/sim_truth.h"
#include "hm/core/units.h"
#include "hm/core/yuyv.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>

using namespace hm;

namespace {

FieldModel spl2012()
{
    auto f = FieldModel::preset("spl2012");
    EXPECT_TRUE(f.ok()) << (f.ok() ? "" : f.message());
    return *f;
}

// A lens far stronger than a Nao's, so that straight lines bend visibly.
SimTruth distortionHeavyTruth(const FieldModel &field)
{
    SimTruth t = SimTruth::nominal(field);
    for (CameraId id : {CameraId::Top, CameraId::Bottom}) {
        CameraTruth &c = id == CameraId::Top ? t.top : t.bottom;
        c.distortion = Distortion::perAxis({-0.28, 0.06, 0.04}, {-0.22, 0.03, 0.03});
        c.intrinsics.u0 += 6.0;
        c.intrinsics.v0 -= 4.0;
    }
    return t;
}

// Intensity (grey) profile of column u between rows v0 and v1.
double grey(const cv::Mat &bgr, int v, int u)
{
    const cv::Vec3b p = bgr.at<cv::Vec3b>(v, u);
    return (double(p[0]) + p[1] + p[2]) / 3.0;
}

} // namespace

TEST(Renderer, LineCentresLieWhereTheCameraModelProjectsThem)
{
    // Sub-pixel accuracy of the paint's edges through a strongly distorting lens: along image
    // columns, the intensity-weighted centre of each rendered line must sit within 0.3 px of the
    // projection of the line's centre line.
    const FieldModel field = spl2012();
    const SimTruth truth = distortionHeavyTruth(field);
    const Renderer renderer(field);
    RenderOptions options;
    options.degrade = false;
    int checked = 0;
    double worst = 0.0;
    for (CameraId cam : {CameraId::Bottom, CameraId::Top}) {
        for (double pitch_deg : {-20.0, 0.0, 18.0}) {
            for (double yaw_deg : {0.0, 25.0}) {
                const HeadAngles head{degToRad(yaw_deg), degToRad(pitch_deg)};
                const CameraView view = truth.trueView(cam, head);
                const RenderedFrame f = renderer.render(truth, cam, head, 1, options);
                const Intrinsics &in = view.model().intrinsics();
                for (const FieldLine &line : field.lines()) {
                    // Sample the centre line; wherever it crosses a test column, compare.
                    for (int u = 40; u < in.width - 40; u += 40) {
                        std::optional<Eigen::Vector2d> prev;
                        const int n = 4000;
                        for (int i = 0; i <= n; ++i) {
                            const Eigen::Vector2d fp = line.a + (line.b - line.a) * (double(i) / n);
                            auto px = view.groundToPixel(truth.placement.toRobot(fp));
                            if (px && prev && (prev->x() - u) * (px->x() - u) <= 0 &&
                                std::abs(px->x() - prev->x()) < 2.0) {
                                const double t = (u - prev->x()) / (px->x() - prev->x());
                                const double v_true = prev->y() + t * (px->y() - prev->y());
                                // Only steep crossings (line near horizontal in the image) that
                                // span at least 3 px, away from junctions and image borders.
                                const double slope = std::abs((px->y() - prev->y()) /
                                                              (px->x() - prev->x() + 1e-12));
                                if (slope > 0.3 || v_true < 20 || v_true > in.height - 20)
                                    break;
                                // Width of the line in pixels, from the model.
                                const GroundPoint g = view.pixelToGround({double(u), v_true});
                                if (!g.onGround())
                                    break;
                                const GroundPoint g1 = view.pixelToGround({double(u), v_true + 1});
                                if (!g1.onGround())
                                    break;
                                const double mm_per_px = (g1.robot_xy_mm - g.robot_xy_mm).norm();
                                const double width_px = field.lineWidthMm() / mm_per_px;
                                if (width_px < 3.0 || width_px > 30.0)
                                    break;
                                // Skip crossings near another element (junctions, circle).
                                const Eigen::Vector2d here = truth.placement.toField(g.robot_xy_mm);
                                bool crowded = false;
                                for (const FieldLine &o : field.lines()) {
                                    if (&o == &line)
                                        continue;
                                    const Eigen::Vector2d d = o.b - o.a;
                                    const double s = std::clamp((here - o.a).dot(d) / d.squaredNorm(), 0.0, 1.0);
                                    crowded = crowded || (o.a + s * d - here).norm() < 300.0;
                                }
                                for (const FieldCircle &c : field.circles())
                                    crowded = crowded || std::abs((here - c.centre).norm() - c.radius_mm) < 300.0;
                                for (const FieldMark &m : field.marks())
                                    crowded = crowded || (here - m.centre).norm() < 300.0;
                                if (crowded)
                                    break;
                                const int half = int(std::ceil(width_px)) + 3;
                                const int vc = int(std::lround(v_true));
                                const double base = 0.5 * (grey(f.bgr, vc - half - 2, u) + grey(f.bgr, vc + half + 2, u));
                                double sw = 0.0, sv = 0.0;
                                for (int v = vc - half; v <= vc + half; ++v) {
                                    const double w = std::max(0.0, grey(f.bgr, v, u) - base);
                                    sw += w;
                                    sv += w * v;
                                }
                                ASSERT_GT(sw, 0.0);
                                const double err = std::abs(sv / sw - v_true);
                                worst = std::max(worst, err);
                                EXPECT_LT(err, 0.3) << toString(cam) << " pitch " << pitch_deg
                                                    << " yaw " << yaw_deg << " line " << line.name
                                                    << " u " << u << " v " << v_true;
                                ++checked;
                                break;
                            }
                            prev = px;
                        }
                    }
                }
            }
        }
    }
    EXPECT_GE(checked, 20) << "too few line crossings were checked for the test to mean anything";
    std::printf("checked %d line crossings, worst centre error %.3f px\n", checked, worst);
}

TEST(Renderer, IsDeterministicForASeedAndNoiseChangesWithIt)
{
    const FieldModel field = spl2012();
    const SimTruth truth = SimTruth::random(3, field);
    const Renderer renderer(field);
    const HeadAngles head{0.0, degToRad(10.0)};
    const RenderedFrame a = renderer.render(truth, CameraId::Bottom, head, 42);
    const RenderedFrame b = renderer.render(truth, CameraId::Bottom, head, 42);
    const RenderedFrame c = renderer.render(truth, CameraId::Bottom, head, 43);
    EXPECT_EQ(cv::norm(a.bgr, b.bgr, cv::NORM_INF), 0.0);
    EXPECT_GT(cv::norm(a.bgr, c.bgr, cv::NORM_L1), 0.0);
    EXPECT_EQ(a.bgr.size(), cv::Size(640, 480));
    EXPECT_EQ(a.yuyv.type(), CV_8UC2);
    EXPECT_EQ(cv::norm(a.yuyv, bgrToYuyv(a.bgr), cv::NORM_INF), 0.0);
}

TEST(Renderer, LabelsShowFieldLinesAndSkyWhereExpected)
{
    const FieldModel field = spl2012();
    SimTruth truth = SimTruth::nominal(field);
    const Renderer renderer(field);
    RenderOptions options;
    options.labels = true;
    options.degrade = false;
    // Top camera looking level: the horizon crosses the image, sky above, carpet below.
    const RenderedFrame f = renderer.render(truth, CameraId::Top, {0.0, 0.0}, 1, options);
    ASSERT_EQ(f.labels.type(), CV_8UC1);
    EXPECT_EQ(f.labels.at<std::uint8_t>(5, 320), std::uint8_t(Label::Background));
    EXPECT_EQ(f.labels.at<std::uint8_t>(470, 320), std::uint8_t(Label::Field));
    int lines = 0;
    for (int v = 0; v < f.labels.rows; ++v)
        for (int u = 0; u < f.labels.cols; ++u)
            lines += f.labels.at<std::uint8_t>(v, u) == std::uint8_t(Label::Line);
    EXPECT_GT(lines, 500);
    // Line pixels are bright, field pixels green-dominant.
    const cv::Vec3b field_px = f.bgr.at<cv::Vec3b>(470, 320);
    EXPECT_GT(field_px[1], field_px[0]);
    EXPECT_GT(field_px[1], field_px[2]);
}

TEST(Renderer, DistractorsAppearInTheLabelImage)
{
    const FieldModel field = spl2012();
    SimTruth truth = SimTruth::nominal(field);
    // A ball and a robot straight ahead of the robot.
    const Eigen::Vector2d ahead = truth.placement.toField({1000.0, 0.0});
    const Eigen::Vector2d left = truth.placement.toField({1800.0, 500.0});
    truth.distractors = {{Distractor::Kind::Ball, ahead, 100.0}, {Distractor::Kind::Robot, left, 250.0}};
    const Renderer renderer(field);
    RenderOptions options;
    options.labels = true;
    const RenderedFrame f = renderer.render(truth, CameraId::Top, {0.0, degToRad(15.0)}, 1, options);
    int ball = 0, robot = 0;
    for (int v = 0; v < f.labels.rows; ++v)
        for (int u = 0; u < f.labels.cols; ++u) {
            ball += f.labels.at<std::uint8_t>(v, u) == std::uint8_t(Label::Ball);
            robot += f.labels.at<std::uint8_t>(v, u) == std::uint8_t(Label::Robot);
        }
    EXPECT_GT(ball, 50);
    EXPECT_GT(robot, 200);
}

TEST(Renderer, GoalPostsAreRenderedInTheirColour)
{
    const FieldModel field = spl2012();
    ASSERT_FALSE(field.goals().empty());
    SimTruth truth = SimTruth::nominal(field);
    const Goal &goal = field.goals().front();
    // Stand 1.5 m in front of the goal, facing it.
    const Eigen::Vector2d mid = 0.5 * (goal.left_post + goal.right_post);
    const double dir = mid.x() > 0 ? 1.0 : -1.0;
    truth.placement = {mid.x() - dir * 1500.0, mid.y(), dir > 0 ? 0.0 : kPi};
    const Renderer renderer(field);
    RenderOptions options;
    options.labels = true;
    const RenderedFrame f = renderer.render(truth, CameraId::Top, {0.0, 0.0}, 1, options);
    int goal_px = 0;
    for (int v = 0; v < f.labels.rows; ++v)
        for (int u = 0; u < f.labels.cols; ++u)
            goal_px += f.labels.at<std::uint8_t>(v, u) == std::uint8_t(Label::Goal);
    EXPECT_GT(goal_px, 1000);
}
