// hmanager-cli segment FRAME --lut TABLE [--profiles P.xml [--camera C --head-pitch DEG
// [--head-yaw DEG] [--config CONFIG.xml]]] --out OVERLAY.png [--json]: classes, blobs and
// recognised landmarks of a frame.
#include "cli_common.h"

#include "hm/core/blobs.h"
#include "hm/core/landmarks.h"
#include "hm/core/lut.h"
#include "hm/core/lut_seed.h"
#include "hm/core/pitch_profile.h"
#include "hm/core/robot_config.h"
#include "hm/core/segmentation.h"
#include "hm/core/units.h"

#include <QJsonArray>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>

namespace hmcli {

namespace {

QJsonValue optionalNumber(const std::optional<double> &v)
{
    return v ? QJsonValue(*v) : QJsonValue(QJsonValue::Null);
}

QJsonObject candidateJson(const hm::LandmarkCandidate &c)
{
    QJsonObject o;
    o["profile"] = qstr(c.profile);
    o["kind"] = qstr(hm::toString(c.kind));
    o["verdict"] = c.accepted ? "accepted" : "rejected";
    o["reason"] = qstr(c.reason);
    o["pixel"] = QJsonArray{c.pixel.x(), c.pixel.y()};
    if (c.kind == hm::LandmarkKind::GoalPost || c.kind == hm::LandmarkKind::Ball)
        o["bbox_px"] = QJsonArray{c.min_u, c.min_v, c.max_u, c.max_v};
    QJsonArray ends;
    for (const Eigen::Vector2d &e : c.ends)
        ends.append(QJsonArray{e.x(), e.y()});
    if (!ends.isEmpty())
        o["ends"] = ends;
    QJsonArray failed;
    for (const hm::LandmarkCheck &f : c.failed) {
        QJsonObject k;
        k["quantity"] = qstr(f.quantity);
        k["measured"] = f.measured;
        k["min"] = optionalNumber(f.min);
        k["max"] = optionalNumber(f.max);
        k["at_least"] = f.at_least; // measured is a lower bound (a part cut by the frame)
        failed.append(k);
    }
    o["failed"] = failed;
    QJsonObject measured;
    for (const auto &[q, v] : c.measured)
        measured[qstr(q)] = v;
    o["measured"] = measured;
    QJsonArray unchecked;
    for (const std::string &u : c.unchecked)
        unchecked.append(qstr(u));
    o["unchecked"] = unchecked;
    return o;
}

} // namespace

int runSegment(const QStringList &args)
{
    QCommandLineParser parser;
    parser.addPositionalArgument("FRAME", "PNG or JPEG frame.");
    const QCommandLineOption lut_opt("lut", "Colour table.", "TABLE");
    const QCommandLineOption out("out", "Overlay to write (PNG).", "OVERLAY");
    const QCommandLineOption profiles("profiles", "Landmark profiles: recognise landmarks.", "P.xml");
    const QCommandLineOption camera("camera", "Camera of the frame (top or bottom), for the horizon.", "CAMERA");
    const QCommandLineOption head_yaw("head-yaw", "Head yaw of the frame (degrees).", "DEG");
    const QCommandLineOption head_pitch("head-pitch", "Head pitch of the frame (degrees).", "DEG");
    const QCommandLineOption config_opt("config", "The robot's configuration: the horizon from its calibrated "
                                                  "lens, pitch profile and mount roll (default: the nominal "
                                                  "Nao V6 head and lens).", "CONFIG.xml");
    const QCommandLineOption min_area("min-area", "Smallest blob drawn and listed (pixels).", "N", "30");
    const QCommandLineOption json("json", "Print classes, blobs and landmarks as one JSON object.");
    parser.addOptions({lut_opt, out, profiles, camera, head_yaw, head_pitch, config_opt, min_area, json});
    int exit = kOk;
    if (!parseCommand(parser, args, "segment", "Segment a frame with a colour table.", exit))
        return exit;
    const QStringList pos = parser.positionalArguments();
    if (pos.size() != 1)
        return usage("segment", "expected one frame");
    if (!parser.isSet(lut_opt) || !parser.isSet(out))
        return usage("segment", "--lut TABLE and --out OVERLAY.png are required");
    const bool any_head = parser.isSet(camera) || parser.isSet(head_yaw) || parser.isSet(head_pitch) ||
                          parser.isSet(config_opt);
    if (any_head && !parser.isSet(profiles))
        return usage("segment", "--camera, --head-yaw, --head-pitch and --config need --profiles");
    std::optional<hm::FrameInfo> head_info;
    if (any_head) {
        if (!parser.isSet(camera) || !parser.isSet(head_pitch))
            return usage("segment", "the horizon needs --camera and --head-pitch (--head-yaw defaults to 0)");
        const auto cam = hm::cameraIdFromString(str(parser.value(camera)));
        if (!cam)
            return usage("segment", "--camera must be top or bottom, not '" + parser.value(camera) + "'");
        bool pitch_ok = false, yaw_ok = true;
        hm::FrameInfo info;
        info.camera = *cam;
        info.head.pitch_rad = hm::degToRad(parser.value(head_pitch).toDouble(&pitch_ok));
        if (parser.isSet(head_yaw))
            info.head.yaw_rad = hm::degToRad(parser.value(head_yaw).toDouble(&yaw_ok));
        if (!pitch_ok || !yaw_ok)
            return usage("segment", "--head-yaw and --head-pitch must be numbers (degrees)");
        head_info = info;
    }
    std::optional<hm::RobotConfig> config;
    if (parser.isSet(config_opt)) {
        auto c = hm::RobotConfig::read(str(parser.value(config_opt)));
        if (!c)
            return fail("segment", qstr(c.message()));
        config = std::move(*c);
    }
    std::optional<hm::LandmarkProfiles> landmark_profiles;
    if (parser.isSet(profiles)) {
        auto p = hm::LandmarkProfiles::load(str(parser.value(profiles)));
        if (!p)
            return fail("segment", qstr(p.message()));
        landmark_profiles = std::move(*p);
    }
    bool ok = false;
    const int min_area_px = parser.value(min_area).toInt(&ok);
    if (!ok || min_area_px < 1)
        return usage("segment", "--min-area must be a positive integer");
    auto lut = hm::ColourLut::load(str(parser.value(lut_opt)));
    if (!lut)
        return fail("segment", qstr(lut.message()));
    const cv::Mat bgr = cv::imread(str(pos.at(0)), cv::IMREAD_COLOR);
    if (bgr.empty())
        return fail("segment", pos.at(0) + ": cannot read the frame (PNG or JPEG expected)");
    cv::Mat classes;
    if (hm::Status s = hm::classifyBgr(*lut, bgr, hm::Resolution::Full, classes); !s)
        return fail("segment", pos.at(0) + ": " + qstr(s.message()));
    hm::BlobFinder finder;
    finder.find(classes, min_area_px);
    std::optional<hm::Landmarks> landmarks;
    if (landmark_profiles) {
        // The horizon from the head angles and the camera as calibrated, else the nominal Nao V6
        // head and lens, at the frame's size.
        std::optional<hm::CameraView> view;
        if (head_info) {
            head_info->width = bgr.cols;
            head_info->height = bgr.rows;
            view = config ? hm::calibratedView(*config, head_info->camera, head_info->head, bgr.cols, bgr.rows)
                          : hm::nominalView(*head_info);
        }
        auto found = hm::recogniseLandmarks(*landmark_profiles, *lut, classes, bgr, view);
        if (!found)
            return fail("segment", pos.at(0) + ": " + qstr(found.message()));
        landmarks = std::move(*found);
    }

    cv::Mat overlay = hm::renderClasses(*lut, classes, bgr);
    for (const hm::Blob &b : finder.blobs()) {
        const hm::ColourClass &c = lut->classes().at(b.cls);
        // Boxes in the inverse of the class colour, so a box shows on its own blob.
        const cv::Scalar colour(255 - c.display_b, 255 - c.display_g, 255 - c.display_r);
        cv::rectangle(overlay, cv::Point(b.min_u, b.min_v), cv::Point(b.max_u, b.max_v), colour, 1);
    }
    if (landmarks)
        hm::drawLandmarks(overlay, *landmarks);
    if (!cv::imwrite(str(parser.value(out)), overlay))
        return fail("segment", parser.value(out) + ": cannot write the overlay");

    std::vector<double> share(std::size_t(lut->classes().size()), 0.0);
    for (int v = 0; v < classes.rows; ++v)
        for (int u = 0; u < classes.cols; ++u)
            share[classes.at<hm::ClassId>(v, u)] += 1.0 / double(classes.total());
    if (parser.isSet(json)) {
        QJsonObject o;
        o["frame"] = pos.at(0);
        o["overlay"] = parser.value(out);
        QJsonObject cls;
        for (int i = 0; i < lut->classes().size(); ++i)
            cls[qstr(lut->classes().at(hm::ClassId(i)).name)] = share[std::size_t(i)];
        o["class_share"] = cls;
        QJsonArray blobs;
        for (const hm::Blob &b : finder.blobs()) {
            QJsonObject k;
            k["class"] = qstr(lut->classes().at(b.cls).name);
            k["area_px"] = b.area_px;
            k["runs"] = b.runs;
            k["bbox_px"] = QJsonArray{b.min_u, b.min_v, b.max_u, b.max_v};
            k["centroid_px"] = QJsonArray{b.centroid_u, b.centroid_v};
            blobs.append(k);
        }
        o["blobs"] = blobs;
        QJsonArray lm;
        if (landmarks)
            for (const hm::LandmarkCandidate &c : landmarks->candidates)
                lm.append(candidateJson(c));
        o["landmarks"] = lm;
        o["horizon"] = landmarks && landmarks->horizon ? QJsonValue(true) : QJsonValue(false);
        if (landmarks && landmarks->horizon) // its row at the image's centre column
            o["horizon_row_px"] = landmarks->horizon->vAt(0.5 * bgr.cols);
        printJson(o);
    } else {
        std::printf("%s: %zu blobs of at least %d px, overlay %s\n", qPrintable(pos.at(0)),
                    finder.blobs().size(), min_area_px, qPrintable(parser.value(out)));
        for (int i = 0; i < lut->classes().size(); ++i)
            if (share[std::size_t(i)] > 0)
                std::printf("  %-12s %5.1f %%\n", lut->classes().at(hm::ClassId(i)).name.c_str(),
                            100.0 * share[std::size_t(i)]);
        if (landmarks) {
            std::printf("landmarks (%s):\n", landmarks->horizon ? "horizon from the head angles"
                                                                 : "no head angles: no horizon");
            for (const hm::LandmarkCandidate &c : landmarks->candidates)
                if (c.accepted)
                    std::printf("  %-12s accepted at (%.0f, %.0f)\n", c.profile.c_str(), c.pixel.x(),
                                c.pixel.y());
            std::size_t rejected = 0;
            for (const hm::LandmarkCandidate &c : landmarks->candidates)
                rejected += c.accepted ? 0 : 1;
            std::printf("  %zu candidates rejected (--json lists every one with its reason)\n", rejected);
        }
    }
    return kOk;
}

} // namespace hmcli
