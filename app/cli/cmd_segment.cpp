// hmanager-cli segment FRAME --lut TABLE --out OVERLAY.png [--json]: classes and blobs of a frame.
#include "cli_common.h"

#include "hm/core/blobs.h"
#include "hm/core/lut.h"
#include "hm/core/segmentation.h"

#include <QJsonArray>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>

namespace hmcli {

int runSegment(const QStringList &args)
{
    QCommandLineParser parser;
    parser.addPositionalArgument("FRAME", "PNG or JPEG frame.");
    const QCommandLineOption lut_opt("lut", "Colour table.", "TABLE");
    const QCommandLineOption out("out", "Overlay to write (PNG).", "OVERLAY");
    const QCommandLineOption profiles("profiles", "Landmark profiles (not implemented yet).", "P");
    const QCommandLineOption min_area("min-area", "Smallest blob drawn and listed (pixels).", "N", "30");
    const QCommandLineOption json("json", "Print classes and blobs as one JSON object.");
    parser.addOptions({lut_opt, out, profiles, min_area, json});
    int exit = kOk;
    if (!parseCommand(parser, args, "segment", "Segment a frame with a colour table.", exit))
        return exit;
    const QStringList pos = parser.positionalArguments();
    if (pos.size() != 1)
        return usage("segment", "expected one frame");
    if (!parser.isSet(lut_opt) || !parser.isSet(out))
        return usage("segment", "--lut TABLE and --out OVERLAY.png are required");
    if (parser.isSet(profiles))
        return fail("segment", "landmark recognition (--profiles) is not implemented yet");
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

    cv::Mat overlay = hm::renderClasses(*lut, classes, bgr);
    for (const hm::Blob &b : finder.blobs()) {
        const hm::ColourClass &c = lut->classes().at(b.cls);
        // Boxes in the inverse of the class colour, so a box shows on its own blob.
        const cv::Scalar colour(255 - c.display_b, 255 - c.display_g, 255 - c.display_r);
        cv::rectangle(overlay, cv::Point(b.min_u, b.min_v), cv::Point(b.max_u, b.max_v), colour, 1);
    }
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
        o["landmarks"] = QJsonArray(); // recognition not implemented yet
        printJson(o);
    } else {
        std::printf("%s: %zu blobs of at least %d px, overlay %s\n", qPrintable(pos.at(0)),
                    finder.blobs().size(), min_area_px, qPrintable(parser.value(out)));
        for (int i = 0; i < lut->classes().size(); ++i)
            if (share[std::size_t(i)] > 0)
                std::printf("  %-12s %5.1f %%\n", lut->classes().at(hm::ClassId(i)).name.c_str(),
                            100.0 * share[std::size_t(i)]);
    }
    return kOk;
}

} // namespace hmcli
