// The batch re-fit's own parts: inputs, comparison, report, history. The fits themselves run end to
// end from the command line in tests/cli/refit.cmake.
#include "hm/core/config_compare.h"
#include "hm/core/config_history.h"
#include "hm/core/extrinsic_fit.h"
#include "hm/core/field_model.h"
#include "hm/core/refit.h"
#include "hm/core/refit_report.h"
#include "hm/core/units.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace fs = std::filesystem;
using hm::CameraId;
using hm::RobotConfig;

namespace {

class TempDir
{
public:
    explicit TempDir(const std::string &tag)
        : m_path(fs::temp_directory_path() /
                 ("hm_test_refit_" + tag + "_" + std::to_string(::getpid())))
    {
        fs::remove_all(m_path);
        fs::create_directories(m_path);
    }
    ~TempDir() { fs::remove_all(m_path); }
    const fs::path &path() const { return m_path; }

private:
    fs::path m_path;
};

/// A tiny image set: `n` grey frames of one purpose.
void writeSet(const fs::path &dir, hm::Purpose purpose, int n, const std::string &robot = "nao-1")
{
    auto w = hm::ImageSetWriter::create(dir.string(), "spl2012", robot);
    ASSERT_TRUE(w) << w.message();
    for (int i = 0; i < n; ++i) {
        hm::FrameInfo f;
        f.purpose = purpose;
        f.camera = CameraId::Bottom;
        f.width = 64;
        f.height = 48;
        ASSERT_TRUE(w->addFrame(f, cv::Mat(48, 64, CV_8UC3, cv::Scalar(60, 140, 60))));
    }
    ASSERT_TRUE(w->finish());
}

hm::PitchProfile angleProfile(double c0_deg, double se_deg)
{
    hm::PitchProfile p;
    p.form = hm::PitchProfile::Form::AngleCorrection;
    p.degree = 1;
    p.centre_rad = hm::degToRad(10);
    p.scale_rad = hm::degToRad(20);
    p.coefficients = {hm::degToRad(c0_deg), hm::degToRad(0.5)};
    p.std_errors = {hm::degToRad(se_deg), hm::degToRad(0.01)};
    p.min_alpha_rad = hm::degToRad(-10);
    p.max_alpha_rad = hm::degToRad(30);
    p.points = 100;
    return p;
}

RobotConfig configWith(double offset_pitch_deg, double offset_std_deg, double bottom_c0_deg,
                       const std::string &date, const std::string &robot = "nao-1")
{
    RobotConfig c;
    c.robot_id = robot;
    hm::CameraOffset o;
    o.pitch_rad = hm::degToRad(offset_pitch_deg);
    o.pitch_std_rad = hm::degToRad(offset_std_deg);
    o.yaw_rad = hm::degToRad(0.3);
    o.yaw_std_rad = hm::degToRad(0.05);
    o.samples = 10;
    c.offset = o;
    c.bottom.pitch_profile = angleProfile(bottom_c0_deg, 0.02);
    hm::Provenance p;
    p.fit = "extrinsic";
    p.tool_version = "test";
    p.date_utc = date;
    c.provenance.push_back(p);
    return c;
}

const hm::ValueChange *find(const hm::ConfigComparison &c, const std::string &name)
{
    for (const hm::ValueChange &v : c.values)
        if (v.name == name)
            return &v;
    return nullptr;
}

} // namespace

TEST(Report, Base64MatchesRfc4648Vectors)
{
    auto b64 = [](const std::string &s) {
        return hm::base64Encode(reinterpret_cast<const unsigned char *>(s.data()), s.size());
    };
    EXPECT_EQ(b64(""), "");
    EXPECT_EQ(b64("f"), "Zg==");
    EXPECT_EQ(b64("fo"), "Zm8=");
    EXPECT_EQ(b64("foo"), "Zm9v");
    EXPECT_EQ(b64("foob"), "Zm9vYg==");
    EXPECT_EQ(b64("fooba"), "Zm9vYmE=");
    EXPECT_EQ(b64("foobar"), "Zm9vYmFy");
    const unsigned char high[] = {0xff, 0xfe, 0x00};
    EXPECT_EQ(hm::base64Encode(high, 3), "//4A");
}

TEST(Report, EscapesMarkup)
{
    EXPECT_EQ(hm::htmlEscape("a<b & \"c\">"), "a&lt;b &amp; &quot;c&quot;&gt;");
}

TEST(ConfigCompare, FlagsOnlyChangesBeyondTheirUncertainty)
{
    const RobotConfig before = configWith(38.5, 0.05, 1.0, "2026-01-01T00:00:00Z");
    // Offset pitch moves by 0.5 deg against a combined sigma of 0.07: a bent camera. The profile
    // constant moves by 0.02 deg against 0.028: noise.
    const RobotConfig after = configWith(39.0, 0.05, 1.02, "2026-02-01T00:00:00Z");
    const hm::ConfigComparison cmp = hm::compareConfigs(before, after);
    const hm::ValueChange *pitch = find(cmp, "offset.pitch");
    ASSERT_NE(pitch, nullptr);
    EXPECT_NEAR(pitch->delta(), 0.5, 1e-9);
    EXPECT_NEAR(pitch->sigma(), std::hypot(0.05, 0.05), 1e-9);
    ASSERT_TRUE(pitch->zScore());
    EXPECT_NEAR(*pitch->zScore(), 0.5 / std::hypot(0.05, 0.05), 1e-9);
    const hm::ValueChange *mid = find(cmp, "bottom.pitch_profile.correction_at_10.0deg");
    ASSERT_NE(mid, nullptr) << "the profile is compared at the middle of the shared range";
    EXPECT_NEAR(mid->delta(), 0.02, 1e-9);
    const auto moved = cmp.moved(3.0);
    ASSERT_EQ(moved.size(), 1u);
    EXPECT_EQ(moved.front()->name, "offset.pitch");

    // The same configuration never moves; a value without uncertainty is never flagged.
    EXPECT_TRUE(hm::compareConfigs(before, before).moved(3.0).empty());
    const hm::ValueChange *height = find(cmp, "bottom.pitch_profile.height_offset");
    ASSERT_NE(height, nullptr);
    EXPECT_FALSE(height->zScore());
}

TEST(ConfigCompare, ReportsPartsPresentOnOneSideAndFormChanges)
{
    RobotConfig before = configWith(38.5, 0.05, 1.0, "2026-01-01T00:00:00Z");
    RobotConfig after = before;
    after.offset.reset();
    hm::LensCalibration lens;
    lens.intrinsics = hm::naoV6NominalIntrinsics(640, 480);
    after.top.lens = lens;
    after.bottom.pitch_profile->form = hm::PitchProfile::Form::Polynomial;
    const hm::ConfigComparison cmp = hm::compareConfigs(before, after);
    EXPECT_EQ(cmp.only_old, std::vector<std::string>{"offset"});
    EXPECT_EQ(cmp.only_new, std::vector<std::string>{"top.lens"});
    ASSERT_EQ(cmp.notes.size(), 1u);
    EXPECT_NE(cmp.notes.front().find("form changed"), std::string::npos);
}

TEST(ConfigCompare, ComparesTheMountRollWithItsError)
{
    RobotConfig a = configWith(38.5, 0.05, 1.0, "2026-01-01T00:00:00Z");
    RobotConfig b = a;
    a.top.mount = hm::MountCorrection{hm::degToRad(0.5), hm::degToRad(0.2)};
    b.top.mount = hm::MountCorrection{hm::degToRad(1.9), hm::degToRad(0.2)};
    const hm::ConfigComparison cmp = hm::compareConfigs(a, b);
    const hm::ValueChange *roll = find(cmp, "top.mount.roll");
    ASSERT_NE(roll, nullptr);
    EXPECT_EQ(roll->unit, "deg");
    EXPECT_NEAR(roll->delta(), 1.4, 1e-9);
    ASSERT_TRUE(roll->zScore());
    EXPECT_NEAR(*roll->zScore(), 1.4 / std::hypot(0.2, 0.2), 1e-9);
    b.top.mount.reset();
    EXPECT_EQ(hm::compareConfigs(a, b).only_old, std::vector<std::string>{"top.mount"});
}

TEST(ConfigCompare, ComparesLensTermsAndTheirErrors)
{
    RobotConfig a, b;
    hm::LensCalibration lens;
    lens.intrinsics = hm::naoV6NominalIntrinsics(640, 480);
    lens.distortion = hm::Distortion::perAxis({-0.1, 0.02, 0.0}, {-0.12, 0.03, 0.0});
    lens.intrinsics_std = {0.5, 0.5, 0.3, 0.3};
    lens.k_u_std = {0.001, 0.002, 0.003};
    lens.k_v_std = {0.001, 0.002, 0.003};
    a.bottom.lens = lens;
    lens.intrinsics.fx += 5.0; // far beyond 0.5 px errors
    lens.distortion.k_u[0] = -0.1005; // within its error
    b.bottom.lens = lens;
    const hm::ConfigComparison cmp = hm::compareConfigs(a, b);
    ASSERT_NE(find(cmp, "bottom.lens.fx"), nullptr);
    ASSERT_NE(find(cmp, "bottom.lens.k_u1"), nullptr);
    ASSERT_NE(find(cmp, "bottom.lens.distortion_at_corner"), nullptr);
    EXPECT_GT(find(cmp, "bottom.lens.distortion_at_corner")->old_value, 1.0)
        << "a -0.1 r^2 lens displaces the corner by pixels";
    const auto moved = cmp.moved(3.0);
    ASSERT_EQ(moved.size(), 1u);
    EXPECT_EQ(moved.front()->name, "bottom.lens.fx");
}

TEST(RefitInputs, SetsSessionsAndUniqueNames)
{
    TempDir tmp("inputs");
    writeSet(tmp.path() / "a" / "sweep", hm::Purpose::PitchSweep, 2);
    writeSet(tmp.path() / "a" / "radial", hm::Purpose::RadialSweep, 3);
    writeSet(tmp.path() / "b" / "sweep", hm::Purpose::PitchSweep, 1);
    fs::create_directories(tmp.path() / "empty");
    auto in = hm::resolveRefitInputs({(tmp.path() / "a").string(), (tmp.path() / "a" / "sweep").string(),
                                      (tmp.path() / "b" / "sweep").string()});
    ASSERT_TRUE(in) << in.message();
    ASSERT_EQ(in->size(), 3u);
    EXPECT_EQ((*in)[0].name, "a");
    EXPECT_EQ((*in)[0].set_dirs.size(), 2u) << "a session folder brings each of its sets";
    EXPECT_EQ((*in)[0].frames, 5);
    EXPECT_EQ((*in)[1].name, "sweep");
    EXPECT_EQ((*in)[2].name, "sweep-2") << "two sets with one folder name get distinct outputs";
    auto bad = hm::resolveRefitInputs({(tmp.path() / "empty").string()});
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.message().find("empty"), std::string::npos);
    EXPECT_FALSE(hm::resolveRefitInputs({(tmp.path() / "missing").string()}));
}

TEST(RefitSet, FailsClearlyWhenNothingCanBeFitted)
{
    TempDir tmp("nothing");
    writeSet(tmp.path() / "free", hm::Purpose::Free, 2);
    writeSet(tmp.path() / "colour", hm::Purpose::Colour, 2);
    writeSet(tmp.path() / "offset", hm::Purpose::Offset, 2);
    auto in = hm::resolveRefitInputs({(tmp.path() / "free").string(), (tmp.path() / "colour").string(),
                                      (tmp.path() / "offset").string()});
    ASSERT_TRUE(in) << in.message();
    const auto results = hm::refitBatch(*in, {}, 2);
    ASSERT_EQ(results.size(), 3u);
    for (const hm::SetRefit &r : results) {
        EXPECT_FALSE(r.ok);
        EXPECT_NE(r.reason.find("nothing to fit"), std::string::npos) << r.reason;
        EXPECT_NE(r.reason.find(r.input.path), std::string::npos) << "the reason names the set";
    }
    EXPECT_NE(results[1].reason.find("--lut"), std::string::npos) << results[1].reason;
    EXPECT_NE(results[2].reason.find("pitch sweep"), std::string::npos) << results[2].reason;
}

// Head pitch readings of 1e300 (a manifest the reader now refuses) left the fit without any
// placement, and it indexed the empty list (SIGSEGV): it must say why instead.
TEST(ExtrinsicFit, ImpossibleReadingsGiveAnErrorNotACrash)
{
    auto field = hm::FieldModel::preset("spl2012");
    ASSERT_TRUE(field) << field.message();
    hm::SweepMeasurement sweep;
    sweep.set_dir = "impossible";
    sweep.nominal_placement = {-1200.0, 0.0, 0.0};
    for (int i = 0; i < 60; ++i) {
        hm::SweepFrame f;
        f.frame = i;
        f.camera = i % 2 ? CameraId::Top : CameraId::Bottom;
        f.reading = {0.0, (i % 4 < 2 ? 1.0 : -1.0) * 1e300};
        f.camera_height_mm = 480.0;
        f.v_px = {100.0, 240.0, 380.0};
        f.pixel_angle_rad = {0.2, 0.0, -0.2};
        sweep.frames.push_back(f);
    }
    const auto fit = hm::fitExtrinsic({sweep}, *field, hm::HeadGeometry::naoNominal());
    ASSERT_FALSE(fit);
    EXPECT_NE(fit.message().find("extrinsic fit: no placement around the nominal one explains"),
              std::string::npos)
        << fit.message();
}

TEST(RefitSet, ColourStatisticsOnAGivenTable)
{
    TempDir tmp("colour");
    writeSet(tmp.path() / "colour", hm::Purpose::Colour, 3);
    auto classes = hm::ColourClasses::standard();
    ASSERT_TRUE(classes) << classes.message();
    auto lut = hm::ColourLut::create(*classes);
    ASSERT_TRUE(lut);
    // The frames' colour (BGR 60,140,60) is "field"; everything else stays unknown.
    const auto green = classes->require("field");
    ASSERT_TRUE(green) << green.message();
    const hm::Yuv c = hm::yuvFromBgr(60, 140, 60);
    lut->setCell(lut->cellIndex(c), *green);
    hm::RefitOptions o;
    o.lut = *lut;
    auto in = hm::resolveRefitInputs({(tmp.path() / "colour").string()});
    ASSERT_TRUE(in);
    const hm::SetRefit r = hm::refitSet(in->front(), o);
    ASSERT_TRUE(r.ok) << r.reason;
    ASSERT_TRUE(r.colour);
    EXPECT_EQ(r.colour->frames, 3);
    EXPECT_NEAR(r.colour->unknown_share, 0.0, 1e-12);
    for (const auto &s : r.colour->classes)
        EXPECT_NEAR(s.share, s.name == "field" ? 1.0 : 0.0, 1e-12) << s.name;
}

TEST(RefitSet, UsesTheColourTableInTheSetsFolderAndNamesACorruptOne)
{
    TempDir tmp("own_lut");
    writeSet(tmp.path() / "colour", hm::Purpose::Colour, 2);
    auto classes = hm::ColourClasses::standard();
    ASSERT_TRUE(classes) << classes.message();
    auto lut = hm::ColourLut::create(*classes);
    ASSERT_TRUE(lut);
    const auto field = classes->require("field");
    ASSERT_TRUE(field);
    lut->setCell(lut->cellIndex(hm::yuvFromBgr(60, 140, 60)), *field);
    const fs::path table = tmp.path() / "colour" / "table.hmlut";
    ASSERT_TRUE(lut->save(table.string()));
    auto in = hm::resolveRefitInputs({(tmp.path() / "colour").string()});
    ASSERT_TRUE(in);
    const hm::SetRefit r = hm::refitSet(in->front(), {});
    ASSERT_TRUE(r.ok) << r.reason;
    ASSERT_TRUE(r.colour) << "the set's own table is used without --lut";
    EXPECT_NEAR(r.colour->unknown_share, 0.0, 1e-12);

    std::ofstream(table, std::ios::binary | std::ios::trunc) << "HMLUT garbage";
    const hm::SetRefit bad = hm::refitSet(in->front(), {});
    EXPECT_FALSE(bad.ok);
    EXPECT_NE(bad.reason.find("table.hmlut"), std::string::npos) << bad.reason;
}

TEST(Report, ShowsStatusFiguresAndComparison)
{
    hm::SetRefit r;
    r.input.name = "session <1>";
    r.input.set_dirs = {"/sets/a"};
    r.ok = true;
    r.config = configWith(39.0, 0.05, 1.0, "2026-02-01T00:00:00Z");
    hm::DistanceEvaluation ev;
    ev.frames = 4;
    ev.raw_mean_pct = 9.5;
    ev.adjusted_mean_pct = 0.8;
    hm::DistanceBin bin;
    bin.distance_mm = 1500;
    bin.samples = 7;
    bin.adjusted_max_pct = 2.25;
    ev.bins.push_back(bin);
    r.evaluation = ev;
    r.warnings.push_back("a <warning>");
    hm::ReportOptions o;
    o.against = configWith(38.5, 0.05, 1.0, "2026-01-01T00:00:00Z");
    o.against_name = "old.xml";
    const std::string html = hm::refitReportHtml(r, o);
    EXPECT_NE(html.find("<!DOCTYPE html>"), std::string::npos);
    EXPECT_NE(html.find("session &lt;1&gt;"), std::string::npos) << "names are escaped";
    EXPECT_EQ(html.find("session <1>"), std::string::npos);
    EXPECT_NE(html.find("a &lt;warning&gt;"), std::string::npos);
    EXPECT_NE(html.find("Fig. 7"), std::string::npos);
    EXPECT_NE(html.find("2.25"), std::string::npos) << "the bin's figures are in the table";
    EXPECT_NE(html.find("Against old.xml"), std::string::npos);
    EXPECT_NE(html.find("class=\"moved\"><td>offset.pitch"), std::string::npos)
        << "the moved offset is highlighted";

    hm::SetRefit failed;
    failed.input.name = "broken";
    failed.reason = "/sets/broken/frames/0007.png: cannot decode";
    const std::string f = hm::refitReportHtml(failed, o);
    EXPECT_NE(f.find("failed"), std::string::npos);
    EXPECT_NE(f.find("0007.png: cannot decode"), std::string::npos);
    EXPECT_EQ(f.find("Against"), std::string::npos) << "no comparison for a failed set";
}

TEST(History, OrdersByDateAndKeepsOneRobot)
{
    TempDir tmp("history");
    fs::create_directories(tmp.path() / "march");
    ASSERT_TRUE(configWith(38.6, 0.05, 1.0, "2026-03-01T00:00:00Z").write((tmp.path() / "march" / "c.xml").string()));
    ASSERT_TRUE(configWith(38.5, 0.05, 1.0, "2026-01-01T00:00:00Z").write((tmp.path() / "z-jan.xml").string()));
    ASSERT_TRUE(configWith(38.5, 0.05, 1.0, "2026-02-01T00:00:00Z", "nao-2").write((tmp.path() / "other.xml").string()));
    std::ofstream(tmp.path() / "manifest.xml") << "<imageset/>"; // not a configuration: ignored
    std::ofstream(tmp.path() / "bad.xml") << "<hmanager-config version=\"1\" robot=\"nao-1\"><offset";

    auto both = hm::loadConfigHistory(tmp.path().string());
    ASSERT_FALSE(both) << "two robots without --robot";
    EXPECT_NE(both.message().find("nao-2"), std::string::npos);

    auto h = hm::loadConfigHistory(tmp.path().string(), "nao-1");
    ASSERT_TRUE(h) << h.message();
    ASSERT_EQ(h->entries.size(), 2u);
    EXPECT_EQ(h->entries[0].date_utc, "2026-01-01T00:00:00Z");
    EXPECT_EQ(h->entries[1].date_utc, "2026-03-01T00:00:00Z");
    ASSERT_EQ(h->unreadable.size(), 1u);
    EXPECT_NE(h->unreadable.front().find("bad.xml"), std::string::npos);

    const auto values = hm::headlineValues(h->entries[1].config);
    ASSERT_FALSE(values.empty());
    EXPECT_EQ(values.front().name, "offset.pitch");
    EXPECT_NEAR(values.front().value, 38.6, 1e-9);
    const cv::Mat plot = hm::plotConfigHistory(*h);
    EXPECT_EQ(plot.type(), CV_8UC3);
    EXPECT_GT(plot.rows, 200);
    EXPECT_FALSE(hm::loadConfigHistory((tmp.path() / "nowhere").string()));
}
