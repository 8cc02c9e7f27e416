#include "hm/core/robot_config.h"

#include "hm/core/imageset.h"
#include "hm/core/pitch_profile.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <string>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using hm::CameraId;
using hm::PitchProfile;
using hm::RobotConfig;

namespace {

void expectErrorContains(const std::string &message, const std::string &needle)
{
    EXPECT_NE(message.find(needle), std::string::npos)
        << "error \"" << message << "\" does not mention \"" << needle << "\"";
}

std::string readText(const fs::path &path)
{
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void writeText(const fs::path &path, const std::string &text)
{
    std::ofstream(path, std::ios::binary) << text;
}

/// A configuration with every part set, and numbers chosen to catch any rounding on the way:
/// 0.1 + 0.2, a subnormal, -0, values needing all 17 significant digits.
RobotConfig fullConfig()
{
    RobotConfig c;
    c.robot_id = "nao-5 \"Ada\" <&>"; // characters XML has to escape

    hm::LensCalibration lens;
    lens.intrinsics.width = 640;
    lens.intrinsics.height = 480;
    lens.intrinsics.fx = 556.9834781120001;
    lens.intrinsics.fy = 0.1 + 0.2 + 556.0;
    lens.intrinsics.u0 = 319.5000000000001;
    lens.intrinsics.v0 = 239.49999999999997;
    lens.distortion = hm::Distortion::perAxis({-0.1234567890123456, 0.02, 1e-300},
                                              {-0.11, -0.0, 4.9406564584124654e-324});
    lens.intrinsics_std = {0.25, 0.26, 0.5, 0.75};
    lens.k_u_std = {1e-5, 2e-5, 3e-5};
    lens.k_v_std = {4e-5, 5e-5, 6e-5};
    lens.rms_px = 0.31415926535897931;
    lens.views = 24;
    c.top.lens = lens;
    lens.sweep_fy = hm::SweepFy{556.75, 0.61};
    c.bottom.lens = lens;

    PitchProfile angle;
    angle.form = PitchProfile::Form::AngleCorrection;
    angle.degree = 3;
    angle.centre_rad = 0.6108652381980153;
    angle.scale_rad = 0.3;
    angle.coefficients = {0.0123, -0.0045, 0.1 + 0.2, -1.0 / 3.0};
    angle.std_errors = {1e-4, 2e-4, 3e-4, 4e-4};
    // Upper triangle row by row; the diagonal the standard errors' squares.
    angle.covariance = {1e-8, 1e-8, -1.5e-8, 2e-9, 4e-8, 3e-9, -6e-8, 9e-8, 1e-9, 1.6e-7};
    angle.min_alpha_rad = 0.1;
    angle.max_alpha_rad = 1.2;
    angle.rms_residual_mm = 12.5;
    angle.points = 812;
    angle.outliers = 7;
    c.bottom.pitch_profile = angle;
    c.bottom.mount = hm::MountCorrection{-0.012345678901234567, 0.0041, 0.0123, 0.0123};

    hm::LensCalibration brown;
    brown.intrinsics = hm::Intrinsics{1280, 960, 1100.5, 1100.25, 639.5, 479.5};
    brown.distortion = hm::Distortion::brown(-0.2, 0.05, -0.001);
    c.bottom.lens = brown;

    PitchProfile poly;
    poly.form = PitchProfile::Form::Polynomial;
    poly.degree = PitchProfile::kMaxDegree;
    poly.centre_rad = -0.05;
    poly.scale_rad = 0.7;
    for (int i = 0; i <= poly.degree; ++i)
        poly.coefficients.push_back(std::ldexp(1.0 + i / 7.0, 10 - 2 * i));
    poly.min_alpha_rad = -0.6;
    poly.max_alpha_rad = 0.5;
    c.top.pitch_profile = poly; // no std errors: they are optional

    c.offset = hm::CameraOffset{0.6719517620178168, -0.0012, 1e-3, 2e-3, 40};
    hm::Placement placement;
    placement.x_mm = -3200.125;
    placement.y_mm = 0.1 + 0.7;
    placement.heading_rad = -3.1415926535897931;
    c.calibration_placement = placement;
    c.lut = hm::FileReference{"colour/lut.bin", hm::sha256Hex("lut")};
    c.landmark_profiles = hm::FileReference{"landmarks.xml", hm::sha256Hex("landmarks")};

    hm::Provenance extrinsic;
    extrinsic.fit = "extrinsic";
    extrinsic.tool_version = "0.1.0";
    extrinsic.date_utc = "2026-12-14T10:00:00Z";
    extrinsic.imageset_digests = {hm::sha256Hex("set a"), hm::sha256Hex("set b")};
    extrinsic.figures = {{"rms_residual_mm", 12.5}, {"max_error_mm", 0.1 + 0.2},
                         {"placement_shift_mm", -41.0}};
    hm::Provenance intrinsic;
    intrinsic.fit = "intrinsic";
    intrinsic.tool_version = "0.1.0+dirty";
    intrinsic.date_utc = "2026-12-13T23:59:60.25Z";
    c.provenance = {extrinsic, intrinsic};
    return c;
}

void expectSameBits(double a, double b, const char *what)
{
    std::uint64_t x = 0;
    std::uint64_t y = 0;
    std::memcpy(&x, &a, sizeof x);
    std::memcpy(&y, &b, sizeof y);
    EXPECT_EQ(x, y) << what << ": " << a << " vs " << b;
}

void expectSameLens(const hm::LensCalibration &a, const hm::LensCalibration &b)
{
    EXPECT_EQ(a.intrinsics.width, b.intrinsics.width);
    EXPECT_EQ(a.intrinsics.height, b.intrinsics.height);
    expectSameBits(a.intrinsics.fx, b.intrinsics.fx, "fx");
    expectSameBits(a.intrinsics.fy, b.intrinsics.fy, "fy");
    expectSameBits(a.intrinsics.u0, b.intrinsics.u0, "u0");
    expectSameBits(a.intrinsics.v0, b.intrinsics.v0, "v0");
    EXPECT_EQ(a.distortion.model, b.distortion.model);
    for (int i = 0; i < 3; ++i) {
        expectSameBits(a.distortion.k_u[i], b.distortion.k_u[i], "k_u");
        expectSameBits(a.distortion.k_v[i], b.distortion.k_v[i], "k_v");
        expectSameBits(a.k_u_std[i], b.k_u_std[i], "k_u_std");
        expectSameBits(a.k_v_std[i], b.k_v_std[i], "k_v_std");
    }
    for (int i = 0; i < 4; ++i)
        expectSameBits(a.intrinsics_std[i], b.intrinsics_std[i], "intrinsics_std");
    expectSameBits(a.rms_px, b.rms_px, "rms_px");
    EXPECT_EQ(a.views, b.views);
}

void expectSameProfile(const PitchProfile &a, const PitchProfile &b)
{
    EXPECT_EQ(a.form, b.form);
    EXPECT_EQ(a.degree, b.degree);
    expectSameBits(a.centre_rad, b.centre_rad, "centre_rad");
    expectSameBits(a.scale_rad, b.scale_rad, "scale_rad");
    ASSERT_EQ(a.coefficients.size(), b.coefficients.size());
    for (std::size_t i = 0; i < a.coefficients.size(); ++i)
        expectSameBits(a.coefficients[i], b.coefficients[i], "coefficient");
    ASSERT_EQ(a.std_errors.size(), b.std_errors.size());
    for (std::size_t i = 0; i < a.std_errors.size(); ++i)
        expectSameBits(a.std_errors[i], b.std_errors[i], "std_error");
    expectSameBits(a.min_alpha_rad, b.min_alpha_rad, "min_alpha_rad");
    expectSameBits(a.max_alpha_rad, b.max_alpha_rad, "max_alpha_rad");
    expectSameBits(a.rms_residual_mm, b.rms_residual_mm, "rms_residual_mm");
    EXPECT_EQ(a.points, b.points);
    EXPECT_EQ(a.outliers, b.outliers);
}

void expectSameCamera(const hm::CameraCalibration &a, const hm::CameraCalibration &b)
{
    ASSERT_EQ(a.lens.has_value(), b.lens.has_value());
    if (a.lens)
        expectSameLens(*a.lens, *b.lens);
    ASSERT_EQ(a.pitch_profile.has_value(), b.pitch_profile.has_value());
    if (a.pitch_profile)
        expectSameProfile(*a.pitch_profile, *b.pitch_profile);
    ASSERT_EQ(a.mount.has_value(), b.mount.has_value());
    if (a.mount) {
        expectSameBits(a.mount->roll_rad, b.mount->roll_rad, "mount roll");
        expectSameBits(a.mount->roll_std_rad, b.mount->roll_std_rad, "mount roll std");
    }
}

void expectSameConfig(const RobotConfig &a, const RobotConfig &b)
{
    EXPECT_EQ(a.robot_id, b.robot_id);
    expectSameCamera(a.top, b.top);
    expectSameCamera(a.bottom, b.bottom);
    ASSERT_EQ(a.offset.has_value(), b.offset.has_value());
    if (a.offset) {
        expectSameBits(a.offset->pitch_rad, b.offset->pitch_rad, "offset pitch");
        expectSameBits(a.offset->yaw_rad, b.offset->yaw_rad, "offset yaw");
        expectSameBits(a.offset->pitch_std_rad, b.offset->pitch_std_rad, "offset pitch std");
        expectSameBits(a.offset->yaw_std_rad, b.offset->yaw_std_rad, "offset yaw std");
        EXPECT_EQ(a.offset->samples, b.offset->samples);
    }
    ASSERT_EQ(a.calibration_placement.has_value(), b.calibration_placement.has_value());
    if (a.calibration_placement) {
        expectSameBits(a.calibration_placement->x_mm, b.calibration_placement->x_mm, "x_mm");
        expectSameBits(a.calibration_placement->y_mm, b.calibration_placement->y_mm, "y_mm");
        expectSameBits(a.calibration_placement->heading_rad,
                       b.calibration_placement->heading_rad, "heading_rad");
    }
    for (auto member : {&RobotConfig::lut, &RobotConfig::landmark_profiles}) {
        ASSERT_EQ((a.*member).has_value(), (b.*member).has_value());
        if ((a.*member)) {
            EXPECT_EQ((a.*member)->path, (b.*member)->path);
            EXPECT_EQ((a.*member)->sha256, (b.*member)->sha256);
        }
    }
    ASSERT_EQ(a.provenance.size(), b.provenance.size());
    for (std::size_t i = 0; i < a.provenance.size(); ++i) {
        EXPECT_EQ(a.provenance[i].fit, b.provenance[i].fit);
        EXPECT_EQ(a.provenance[i].tool_version, b.provenance[i].tool_version);
        EXPECT_EQ(a.provenance[i].date_utc, b.provenance[i].date_utc);
        EXPECT_EQ(a.provenance[i].imageset_digests, b.provenance[i].imageset_digests);
        ASSERT_EQ(a.provenance[i].figures.size(), b.provenance[i].figures.size());
        for (const auto &[name, value] : a.provenance[i].figures) {
            ASSERT_TRUE(b.provenance[i].figures.count(name)) << name;
            expectSameBits(value, b.provenance[i].figures.at(name), name.c_str());
        }
    }
}

/// Joins lines with '\n' so that tests can count lines: lines[0] is line 1.
std::string lines(std::initializer_list<const char *> text)
{
    std::string out;
    for (const char *line : text)
        out += std::string(line) + "\n";
    return out;
}

/// A version-1 document: line 1 declaration, line 2 root, body from line 3, closing root last.
std::string document(const std::string &body, const std::string &root_attributes =
                                                  "version=\"1\" robot=\"nao-5\"")
{
    return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<hmanager-config " + root_attributes +
           ">\n" + body + "</hmanager-config>\n";
}

/// Parses as "config.xml" and returns the error (empty if it parsed).
std::string parseError(const std::string &xml)
{
    const hm::Result<RobotConfig> result = RobotConfig::parse(xml, "config.xml");
    return result ? std::string() : result.message();
}

const std::string kLens = lines({
    "  <camera name=\"top\">",
    "    <lens rms_px=\"0.3\" views=\"12\">",
    "      <intrinsics width_px=\"640\" height_px=\"480\" fx_px=\"560\" fy_px=\"560\" "
    "u0_px=\"319.5\" v0_px=\"239.5\"/>",
    "      <distortion model=\"per-axis-radial\" k1u=\"-0.1\" k2u=\"0.01\" k3u=\"0\" "
    "k1v=\"-0.09\" k2v=\"0.01\" k3v=\"0\"/>",
    "    </lens>",
    "  </camera>",
});

// kLens with more lines at the end of its <lens>.
std::string lensWith(const std::string &inside)
{
    const std::string end = "    </lens>\n";
    std::string out = kLens;
    out.insert(out.find(end), inside);
    return out;
}

/// A pitch profile on line 4 (inside a bottom camera on line 3) with the given attributes and
/// coefficient lines (from line 5 on).
std::string profileDocument(const std::string &attributes, const std::string &coefficients,
                            const std::string &root_attributes = "version=\"1\" robot=\"nao-5\"")
{
    return document("  <camera name=\"bottom\">\n    <pitch-profile " + attributes + ">\n" +
                        coefficients + "    </pitch-profile>\n  </camera>\n",
                    root_attributes);
}

const std::string kProfileAttributes = "form=\"angle-correction\" degree=\"2\" centre_rad=\"0.6\" "
                                       "scale_rad=\"0.3\" min_alpha_rad=\"0.1\" "
                                       "max_alpha_rad=\"1.2\"";
const std::string kThreeCoefficients = lines({
    "      <coefficient index=\"0\" value=\"0.01\" std_error=\"0.001\"/>",
    "      <coefficient index=\"1\" value=\"-0.002\" std_error=\"0.001\"/>",
    "      <coefficient index=\"2\" value=\"0.05\" std_error=\"0.002\"/>",
});

/// A fresh folder per test, removed afterwards (read-only bits are undone first).
class RobotConfigFileTest : public ::testing::Test
{
protected:
    void SetUp() override
    {
        static std::atomic<int> counter{0};
        m_dir = fs::temp_directory_path() / ("hm_robot_config_test_" +
                                             std::to_string(::getpid()) + "_" +
                                             std::to_string(counter++));
        fs::remove_all(m_dir);
        fs::create_directories(m_dir);
    }
    void TearDown() override
    {
        std::error_code ec;
        fs::permissions(m_dir, fs::perms::owner_all, fs::perm_options::add, ec);
        fs::remove_all(m_dir, ec);
    }

    /// Files in the folder other than the given one: leftover temporary files.
    std::vector<std::string> otherFiles(const std::string &keep) const
    {
        std::vector<std::string> names;
        for (const fs::directory_entry &entry : fs::directory_iterator(m_dir))
            if (entry.path().filename() != keep)
                names.push_back(entry.path().filename().string());
        return names;
    }

    fs::path m_dir;
};

bool haveXmllint()
{
    return std::system("command -v xmllint >/dev/null 2>&1") == 0;
}

/// Runs xmllint against the shipped schema; returns its exit status and puts its output in log.
int xmllint(const fs::path &file, std::string &log)
{
    const fs::path schema = fs::path(HM_SOURCE_DIR) / "resources" / "hmanager-config.xsd";
    const fs::path out = file.string() + ".xmllint.log";
    const std::string command = "xmllint --noout --schema '" + schema.string() + "' '" +
                                file.string() + "' >'" + out.string() + "' 2>&1";
    const int status = std::system(command.c_str());
    log = readText(out);
    fs::remove(out);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

} // namespace

// ---- names --------------------------------------------------------------------------------------

TEST(RobotConfigNames, PitchProfileFormsRoundTripThroughTheirNames)
{
    EXPECT_EQ(hm::toString(PitchProfile::Form::Polynomial), "polynomial");
    EXPECT_EQ(hm::toString(PitchProfile::Form::AngleCorrection), "angle-correction");
    for (auto form : {PitchProfile::Form::Polynomial, PitchProfile::Form::AngleCorrection})
        EXPECT_EQ(hm::pitchProfileFormFromString(hm::toString(form)), form);
    EXPECT_FALSE(hm::pitchProfileFormFromString("Polynomial"));
    EXPECT_FALSE(hm::pitchProfileFormFromString(""));
}

// ---- round trips --------------------------------------------------------------------------------

TEST(RobotConfig, FullConfigRoundTripsExactly)
{
    const RobotConfig original = fullConfig();
    ASSERT_TRUE(original.validate()) << original.validate().message();
    const std::string xml = original.toXml();
    const hm::Result<RobotConfig> back = RobotConfig::parse(xml, "config.xml");
    ASSERT_TRUE(back) << back.message() << "\n" << xml;
    expectSameConfig(original, *back);
    EXPECT_TRUE(std::signbit(back->top.lens->distortion.k_v[1])); // -0 stays -0
    EXPECT_EQ(back->toXml(), xml);
}

TEST(RobotConfig, ToXmlIsDeterministicAndReadable)
{
    const RobotConfig config = fullConfig();
    const std::string xml = config.toXml();
    EXPECT_EQ(config.toXml(), xml);
    EXPECT_EQ(fullConfig().toXml(), xml);
    EXPECT_EQ(xml.rfind("<?xml", 0), 0u);
    EXPECT_NE(xml.find("<hmanager-config version=\"" + std::to_string(RobotConfig::kVersion) +
                       "\" robot=\"nao-5 &quot;Ada&quot; &lt;&amp;&gt;\">"),
              std::string::npos)
        << xml;
    // Top before bottom, whatever was filled in first.
    EXPECT_LT(xml.find("<camera name=\"top\">"), xml.find("<camera name=\"bottom\">"));
    // Figures sorted by name.
    EXPECT_LT(xml.find("max_error_mm"), xml.find("placement_shift_mm"));
    EXPECT_LT(xml.find("placement_shift_mm"), xml.find("\"rms_residual_mm\""));
}

TEST(RobotConfig, PartialConfigsRoundTrip)
{
    RobotConfig bare;
    bare.robot_id = "nao-1";

    RobotConfig profile_only = bare;
    PitchProfile p;
    p.degree = 0;
    p.coefficients = {0.01};
    p.min_alpha_rad = p.max_alpha_rad = 0.5;
    profile_only.bottom.pitch_profile = p;

    RobotConfig lens_only = bare;
    hm::LensCalibration lens;
    lens.intrinsics = hm::Intrinsics{640, 480, 560.0, 561.0, 320.0, 240.0};
    lens_only.top.lens = lens;

    RobotConfig offset_only = bare;
    offset_only.offset = hm::CameraOffset{0.67, 0.001, 0.0, 0.0, 0};

    RobotConfig provenance_only = bare;
    hm::Provenance prov;
    prov.fit = "colour";
    prov.tool_version = "0.1.0";
    prov.date_utc = "2026-01-01T00:00:00Z";
    provenance_only.provenance = {prov};

    for (const RobotConfig *config :
         {&bare, &profile_only, &lens_only, &offset_only, &provenance_only}) {
        const std::string xml = config->toXml();
        const hm::Result<RobotConfig> back = RobotConfig::parse(xml, "partial.xml");
        ASSERT_TRUE(back) << back.message() << "\n" << xml;
        expectSameConfig(*config, *back);
        EXPECT_EQ(back->toXml(), xml);
    }
    // Parts left out are left out of the file, not written as zeros.
    EXPECT_EQ(bare.toXml().find("<camera"), std::string::npos);
    EXPECT_EQ(profile_only.toXml().find("<camera name=\"top\""), std::string::npos);
    EXPECT_EQ(profile_only.toXml().find("std_error"), std::string::npos);
}

TEST(RobotConfig, HandWrittenMinimalFileReadsWithDefaults)
{
    // Quality figures (std errors, rms, counts) are optional and default to 0; the order of the
    // root's children is not the reader's concern; an empty <camera> is allowed.
    const std::string xml = document(lines({
                                         "  <offset pitch_rad=\"0.67\" yaw_rad=\"0\"/>",
                                         "  <camera name=\"bottom\"/>",
                                     }) +
                                     kLens);
    const hm::Result<RobotConfig> config = RobotConfig::parse(xml, "config.xml");
    ASSERT_TRUE(config) << config.message();
    EXPECT_EQ(config->robot_id, "nao-5");
    ASSERT_TRUE(config->top.lens);
    EXPECT_EQ(config->top.lens->intrinsics.fx, 560.0);
    EXPECT_EQ(config->top.lens->intrinsics_std[0], 0.0);
    EXPECT_EQ(config->top.lens->k_u_std[0], 0.0);
    EXPECT_EQ(config->top.lens->views, 12);
    EXPECT_FALSE(config->bottom.lens);
    ASSERT_TRUE(config->offset);
    EXPECT_EQ(config->offset->samples, 0);
    EXPECT_EQ(config->offset->pitch_std_rad, 0.0);
    EXPECT_FALSE(config->lut);
}

TEST(RobotConfig, CoefficientsMayComeInAnyOrder)
{
    const std::string xml =
        profileDocument(kProfileAttributes, lines({
                                                "      <coefficient index=\"2\" value=\"3\"/>",
                                                "      <coefficient index=\"0\" value=\"1\"/>",
                                                "      <coefficient index=\"1\" value=\"2\"/>",
                                            }));
    const hm::Result<RobotConfig> config = RobotConfig::parse(xml, "config.xml");
    ASSERT_TRUE(config) << config.message();
    EXPECT_EQ(config->bottom.pitch_profile->coefficients, (std::vector<double>{1, 2, 3}));
    EXPECT_TRUE(config->bottom.pitch_profile->std_errors.empty());
}

// ---- errors -------------------------------------------------------------------------------------

TEST(RobotConfig, NewerVersionIsRefusedWhole)
{
    // The body would be full of errors for version 4; the version alone decides.
    const std::string xml = document("  <camera name=\"left\"><hologram/></camera>\n",
                                     "version=\"5\" robot=\"nao-5\" colour=\"blue\"");
    EXPECT_EQ(parseError(xml), "config.xml: version 5 is newer than this hmanager supports (4)");
}

TEST(RobotConfig, MissingOrBadVersionAndWrongRootAreRefused)
{
    expectErrorContains(parseError(document("", "robot=\"nao-5\"")),
                        "config.xml:2: <hmanager-config> is missing attribute 'version'");
    expectErrorContains(parseError(document("", "version=\"one\" robot=\"nao-5\"")),
                        "config.xml:2: <hmanager-config> version 'one' is not a positive integer");
    expectErrorContains(parseError(document("", "version=\"0\" robot=\"nao-5\"")),
                        "version '0' is not a positive integer");
    expectErrorContains(parseError("<?xml version=\"1.0\"?>\n<imageset version=\"1\"/>\n"),
                        "config.xml:2: root element is <imageset>, expected <hmanager-config>");
    expectErrorContains(parseError(document("", "version=\"1\"")),
                        "config.xml:2: <hmanager-config> is missing attribute 'robot'");
    expectErrorContains(parseError(document("", "version=\"1\" robot=\"\"")),
                        "has an empty attribute 'robot'");
    expectErrorContains(parseError(""), "config.xml: malformed XML");
}

TEST(RobotConfig, MalformedXmlNamesTheLine)
{
    const std::string xml = document(lines({
        "  <offset pitch_rad=\"0.6\" yaw_rad=\"0\"/>",
        "  <calibration-placement x_mm=\"1\" y_mm=\"2\" heading_rad=\"0\">",
        "  <lut path=\"a\" sha256=\"b\"/>",
    }));
    const std::string error = parseError(xml);
    expectErrorContains(error, "config.xml:");
    expectErrorContains(error, "malformed XML");
    // tinyxml2 names the element it could not close: the unterminated one on line 4.
    EXPECT_EQ(error.rfind("config.xml:4: malformed XML: XML_ERROR_MISMATCHED_ELEMENT", 0), 0u)
        << error;
}

TEST(RobotConfig, PitchProfileDegreeAboveMaximumIsRefused)
{
    const std::string xml =
        profileDocument("form=\"polynomial\" degree=\"9\" centre_rad=\"0\" scale_rad=\"1\" "
                        "min_alpha_rad=\"0\" max_alpha_rad=\"1\"",
                        kThreeCoefficients);
    EXPECT_EQ(parseError(xml), "config.xml:4: <pitch-profile> degree 9 is above the maximum 8");
    expectErrorContains(parseError(profileDocument(
                            "form=\"polynomial\" degree=\"-1\" centre_rad=\"0\" scale_rad=\"1\" "
                            "min_alpha_rad=\"0\" max_alpha_rad=\"1\"",
                            kThreeCoefficients)),
                        "config.xml:4: <pitch-profile> degree -1 is negative");
}

TEST(RobotConfig, CoefficientCountMustBeDegreePlusOne)
{
    const std::string two = lines({
        "      <coefficient index=\"0\" value=\"0.01\"/>",
        "      <coefficient index=\"1\" value=\"0.02\"/>",
    });
    EXPECT_EQ(parseError(profileDocument(kProfileAttributes, two)),
              "config.xml:4: <pitch-profile> has 2 coefficients; degree 2 needs 3");
    EXPECT_EQ(parseError(profileDocument(kProfileAttributes, "")),
              "config.xml:4: <pitch-profile> has 0 coefficients; degree 2 needs 3");

    EXPECT_EQ(parseError(profileDocument(kProfileAttributes,
                                         kThreeCoefficients +
                                             "      <coefficient index=\"3\" value=\"1\"/>\n")),
              "config.xml:4: <pitch-profile> has 4 coefficients; degree 2 needs 3");

    const std::string out_of_range = lines({
        "      <coefficient index=\"0\" value=\"0.01\"/>",
        "      <coefficient index=\"1\" value=\"0.02\"/>",
        "      <coefficient index=\"3\" value=\"0.03\"/>",
    });
    EXPECT_EQ(parseError(profileDocument(kProfileAttributes, out_of_range)),
              "config.xml:7: <coefficient> index 3 is outside 0..2 (degree 2)");

    const std::string repeated = lines({
        "      <coefficient index=\"0\" value=\"0.01\"/>",
        "      <coefficient index=\"1\" value=\"0.02\"/>",
        "      <coefficient index=\"1\" value=\"0.03\"/>",
    });
    EXPECT_EQ(parseError(profileDocument(kProfileAttributes, repeated)),
              "config.xml:7: <coefficient> index 1 appears more than once (first on line 6)");
}

TEST(RobotConfig, StdErrorsOnAllCoefficientsOrNone)
{
    const std::string partial = lines({
        "      <coefficient index=\"0\" value=\"0.01\" std_error=\"0.001\"/>",
        "      <coefficient index=\"1\" value=\"0.02\"/>",
        "      <coefficient index=\"2\" value=\"0.03\" std_error=\"0.001\"/>",
    });
    EXPECT_EQ(parseError(profileDocument(kProfileAttributes, partial)),
              "config.xml:4: <pitch-profile> has std_error on 2 of 3 coefficients; give it on "
              "all or none");
    const std::string negative = lines({
        "      <coefficient index=\"0\" value=\"0.01\" std_error=\"0.001\"/>",
        "      <coefficient index=\"1\" value=\"0.02\" std_error=\"-0.001\"/>",
        "      <coefficient index=\"2\" value=\"0.03\" std_error=\"0.001\"/>",
    });
    EXPECT_EQ(parseError(profileDocument(kProfileAttributes, negative)),
              "config.xml:6: <coefficient> std_error -0.001 is negative");
}

TEST(RobotConfig, TheProfileCovarianceIsChecked)
{
    const std::string v3 = "version=\"3\" robot=\"nao-5\"";
    auto withCovariance = [&](const std::string &values) {
        return parseError(profileDocument(kProfileAttributes,
                                          kThreeCoefficients + "      <covariance values=\"" + values + "\"/>\n", v3));
    };
    // Degree 2: six values, the diagonal 1e-6, 1e-6, 4e-6 from the std_errors.
    EXPECT_EQ(withCovariance("1e-6 -5e-7 1e-7 1e-6 2e-7 4e-6"), "");
    EXPECT_EQ(withCovariance("1e-6 -5e-7 1e-7 1e-6 2e-7"),
              "config.xml:8: <covariance> has 5 values; degree 2 needs 6 (the upper triangle, row by row)");
    EXPECT_EQ(withCovariance("1e-6 -5e-7 x 1e-6 2e-7 4e-6"),
              "config.xml:8: <covariance> 'x' (value 3) is not a finite number");
    EXPECT_EQ(withCovariance("1e-6 -5e-7 1e-7 -1e-6 2e-7 4e-6"),
              "config.xml:8: <covariance> the variance of coefficient 1 is negative (-1e-06)");
    EXPECT_EQ(withCovariance("1e-6 -5e-7 1e-7 2e-6 2e-7 4e-6"),
              "config.xml:8: <covariance> the variance of coefficient 1 (2e-06) disagrees with its "
              "std_error 0.001");
    EXPECT_EQ(withCovariance("1e-6 -2e-6 1e-7 1e-6 2e-7 4e-6"),
              "config.xml:8: <covariance> coefficients 0 and 1 correlate beyond 1");
    const std::string twice = kThreeCoefficients +
                              "      <covariance values=\"1e-6 0 0 1e-6 0 4e-6\"/>\n"
                              "      <covariance values=\"1e-6 0 0 1e-6 0 4e-6\"/>\n";
    EXPECT_EQ(parseError(profileDocument(kProfileAttributes, twice, v3)),
              "config.xml:9: <covariance> appears more than once in <pitch-profile> (first on line 8)");
    // Version 3's: not in an older file.
    EXPECT_EQ(parseError(profileDocument(kProfileAttributes, twice, "version=\"2\" robot=\"nao-5\"")),
              "config.xml:8: <covariance> in <pitch-profile> needs version 3 (the file says 2)");
}

TEST(RobotConfig, TheSweepsFyIsReadAndChecked)
{
    const std::string v4 = "version=\"4\" robot=\"nao-5\"";
    auto config = RobotConfig::parse(document(lensWith("      <sweep-fy fy_px=\"561.5\" fy_std_px=\"0.7\"/>\n"), v4),
                                     "config.xml");
    ASSERT_TRUE(config.ok()) << config.message();
    const hm::LensCalibration &lens = *config->top.lens;
    ASSERT_TRUE(lens.sweep_fy.has_value());
    EXPECT_EQ(lens.sweep_fy->fy_px, 561.5);
    EXPECT_EQ(lens.sweep_fy->fy_std_px, 0.7);
    // Pixels become angles with the sweep's fy; the intrinsic fit's stays beside it.
    EXPECT_EQ(lens.intrinsics.fy, 560.0);
    EXPECT_EQ(lens.inUse().fy, 561.5);
    EXPECT_EQ(lens.inUse().fx, lens.intrinsics.fx);
    EXPECT_EQ(hm::configuredLens(&*config, CameraId::Top, 640, 480).intrinsics().fy, 561.5);
    EXPECT_EQ(hm::intrinsicFitLens(&*config, CameraId::Top, 640, 480).intrinsics().fy, 560.0);

    EXPECT_EQ(parseError(document(lensWith("      <sweep-fy fy_px=\"0\"/>\n"), v4)),
              "config.xml:7: <sweep-fy> fy_px 0 must be positive");
    EXPECT_EQ(parseError(document(lensWith("      <sweep-fy fy_px=\"561\" fy_std_px=\"-1\"/>\n"), v4)),
              "config.xml:7: <sweep-fy> fy_std_px -1 is negative");
    EXPECT_EQ(parseError(document(lensWith("      <sweep-fy fy_px=\"561\"/>\n      <sweep-fy fy_px=\"562\"/>\n"), v4)),
              "config.xml:8: <sweep-fy> appears more than once in <lens> (first on line 7)");
    // Version 4's: not in an older file.
    EXPECT_EQ(parseError(document(lensWith("      <sweep-fy fy_px=\"561\"/>\n"), "version=\"3\" robot=\"nao-5\"")),
              "config.xml:7: <sweep-fy> in <lens> needs version 4 (the file says 3)");
}

TEST(PitchProfileError, TheCovarianceCountsTheCoefficientsCorrelation)
{
    // Two coefficients known to 0.1 each and correlated -0.9: their sum, the profile at t = 1,
    // is known far better than the standard errors alone say, their difference (t = -1) worse.
    PitchProfile p;
    p.degree = 1;
    p.centre_rad = 0.0;
    p.scale_rad = 1.0;
    p.coefficients = {0.0, 0.0};
    p.std_errors = {0.1, 0.1};
    EXPECT_NEAR(hm::profileStdErrorAt(p, 1.0), std::sqrt(0.02), 1e-12);
    p.covariance = {0.01, -0.009, 0.01};
    EXPECT_NEAR(hm::profileStdErrorAt(p, 1.0), std::sqrt(0.02 - 0.018), 1e-12);
    EXPECT_NEAR(hm::profileStdErrorAt(p, -1.0), std::sqrt(0.02 + 0.018), 1e-12);
    EXPECT_NEAR(hm::profileStdErrorAt(p, 0.0), 0.1, 1e-12);
}

TEST(RobotConfig, OtherPitchProfileValuesAreChecked)
{
    auto withAttributes = [](const std::string &attributes) {
        return parseError(profileDocument(attributes, kThreeCoefficients));
    };
    EXPECT_EQ(withAttributes("form=\"spline\" degree=\"2\" centre_rad=\"0\" scale_rad=\"1\" "
                             "min_alpha_rad=\"0\" max_alpha_rad=\"1\""),
              "config.xml:4: <pitch-profile> unknown form 'spline' (expected polynomial or "
              "angle-correction)");
    EXPECT_EQ(withAttributes("form=\"polynomial\" degree=\"2\" centre_rad=\"0\" scale_rad=\"0\" "
                             "min_alpha_rad=\"0\" max_alpha_rad=\"1\""),
              "config.xml:4: <pitch-profile> scale_rad 0 must be positive");
    EXPECT_EQ(withAttributes("form=\"polynomial\" degree=\"2\" centre_rad=\"0\" scale_rad=\"1\" "
                             "min_alpha_rad=\"1\" max_alpha_rad=\"0.5\""),
              "config.xml:4: <pitch-profile> max_alpha_rad 0.5 is below min_alpha_rad 1");
    EXPECT_EQ(withAttributes("form=\"polynomial\" degree=\"2\" centre_rad=\"0\" scale_rad=\"1\" "
                             "min_alpha_rad=\"0\" max_alpha_rad=\"1\" points=\"-4\""),
              "config.xml:4: <pitch-profile> points -4 is negative");
    EXPECT_EQ(withAttributes("form=\"polynomial\" degree=\"2\" centre_rad=\"0\" scale_rad=\"1\" "
                             "min_alpha_rad=\"0\""),
              "config.xml:4: <pitch-profile> is missing attribute 'max_alpha_rad'");
}

TEST(RobotConfig, UnknownCameraNameIsRefused)
{
    EXPECT_EQ(parseError(document("  <camera name=\"left\"/>\n")),
              "config.xml:3: <camera name='left'> unknown camera 'left' (expected top or bottom)");
    EXPECT_EQ(parseError(document("  <camera/>\n")),
              "config.xml:3: <camera> is missing attribute 'name'");
}

TEST(RobotConfig, RepeatedElementsAreRefused)
{
    EXPECT_EQ(parseError(document(kLens + kLens)),
              "config.xml:9: <camera name='top'> appears more than once in <hmanager-config> "
              "(first on line 3)");
    EXPECT_EQ(parseError(document(lines({
                  "  <offset pitch_rad=\"0.6\" yaw_rad=\"0\"/>",
                  "  <offset pitch_rad=\"0.7\" yaw_rad=\"0\"/>",
              }))),
              "config.xml:4: <offset> appears more than once in <hmanager-config> (first on "
              "line 3)");
    const std::string two_lenses = lines({
        "  <camera name=\"top\">",
        "    <lens><intrinsics width_px=\"640\" height_px=\"480\" fx_px=\"560\" fy_px=\"560\" "
        "u0_px=\"319.5\" v0_px=\"239.5\"/>",
        "      <distortion model=\"none\" k1u=\"0\" k2u=\"0\" k3u=\"0\" k1v=\"0\" k2v=\"0\" "
        "k3v=\"0\"/></lens>",
        "    <lens/>",
        "  </camera>",
    });
    EXPECT_EQ(parseError(document(two_lenses)),
              "config.xml:6: <lens> appears more than once in <camera name='top'> (first on line "
              "4)");
    const std::string figures = lines({
        "  <provenance fit=\"extrinsic\" tool_version=\"0.1\" date_utc=\"2026-12-14T10:00:00Z\">",
        "    <figure name=\"rms_mm\" value=\"1\"/>",
        "    <figure name=\"rms_mm\" value=\"2\"/>",
        "  </provenance>",
    });
    EXPECT_EQ(parseError(document(figures)),
              "config.xml:5: <figure name='rms_mm'> appears more than once in <provenance> "
              "(first on line 4)");
}

TEST(RobotConfig, MissingRequiredAttributesAreNamed)
{
    std::string xml = document(kLens);
    const std::string fx = "fx_px=\"560\" ";
    xml.erase(xml.find(fx), fx.size());
    EXPECT_EQ(parseError(xml), "config.xml:5: <intrinsics> is missing attribute 'fx_px'");

    EXPECT_EQ(parseError(document("  <calibration-placement x_mm=\"1\" y_mm=\"2\"/>\n")),
              "config.xml:3: <calibration-placement> is missing attribute 'heading_rad'");
    EXPECT_EQ(parseError(document("  <lut sha256=\"" + hm::sha256Hex("") + "\"/>\n")),
              "config.xml:3: <lut> is missing attribute 'path'");
    EXPECT_EQ(parseError(document("  <provenance fit=\"x\" tool_version=\"1\"/>\n")),
              "config.xml:3: <provenance> is missing attribute 'date_utc'");
    EXPECT_EQ(parseError(document("  <camera name=\"top\"><lens/></camera>\n")),
              "config.xml:3: <lens> has no <intrinsics> element");
}

TEST(RobotConfig, BadNumbersAreRefusedWithTheLine)
{
    for (const char *bad : {"0,5", "1.5rad", "", " 1", "nan", "inf", "1e999", "+1", "0x10"}) {
        std::string xml = document(kLens);
        const std::string good = "u0_px=\"319.5\"";
        xml.replace(xml.find(good), good.size(), std::string("u0_px=\"") + bad + "\"");
        EXPECT_EQ(parseError(xml), std::string("config.xml:5: <intrinsics> attribute 'u0_px' is "
                                               "not a finite number: '") +
                                       bad + "'");
    }
    EXPECT_EQ(parseError(document("  <offset pitch_rad=\"0.6\" yaw_rad=\"0\" samples=\"4.5\"/>\n")),
              "config.xml:3: <offset> attribute 'samples' is not an integer: '4.5'");
    EXPECT_EQ(parseError(document("  <offset pitch_rad=\"0.6\" yaw_rad=\"0\" "
                                  "yaw_std_rad=\"-1\"/>\n")),
              "config.xml:3: <offset> yaw_std_rad -1 is negative");
    std::string zero_width = document(kLens);
    zero_width.replace(zero_width.find("width_px=\"640\""), 14, "width_px=\"0\"");
    EXPECT_EQ(parseError(zero_width), "config.xml:5: <intrinsics> width_px 0 is outside [160, "
                                      "1280] (the image widths a Nao camera delivers)");
}

// Values no Nao camera or head can have are refused with the limit, so that no fit or view is
// ever built on them (a bottom lens with width_px="1" was silently replaced by the nominal one).
TEST(RobotConfig, PhysicallyImpossibleValuesAreRefusedWithTheLimit)
{
    struct Case {
        const char *good;
        const char *bad;
        const char *needle;
    };
    const Case lens_cases[] = {
        {"fx_px=\"560\"", "fx_px=\"1e-300\"",
         "config.xml:5: <intrinsics> fx_px 1e-300 is outside [32, 3200]"},
        {"fy_px=\"560\"", "fy_px=\"1e300\"", "<intrinsics> fy_px 1e+300 is outside [32, 3200]"},
        {"width_px=\"640\"", "width_px=\"2147483647\"",
         "<intrinsics> width_px 2147483647 is outside [160, 1280]"},
        {"width_px=\"640\"", "width_px=\"1\"", "<intrinsics> width_px 1 is outside [160, 1280]"},
        {"height_px=\"480\"", "height_px=\"961\"", "height_px 961 is outside [120, 960]"},
        {"u0_px=\"319.5\"", "u0_px=\"5000\"", "u0_px 5000 is outside [-320, 960]"},
        {"k1u=\"-0.1\"", "k1u=\"1e300\"",
         "config.xml:6: <distortion> k1u 1e+300 is outside [-100, 100] (no lens bends that far)"},
        {"k1u=\"-0.1\"", "k1u=\"-1e300\"", "k1u -1e+300 is outside [-100, 100]"},
        {"k2v=\"0.01\"", "k2v=\"-101\"", "k2v -101 is outside [-100, 100]"},
    };
    for (const Case &c : lens_cases) {
        std::string xml = document(kLens);
        xml.replace(xml.find(c.good), std::strlen(c.good), c.bad);
        expectErrorContains(parseError(xml), c.needle);
    }
    expectErrorContains(
        parseError(document("  <camera name=\"top\">\n    <mount roll_rad=\"1e300\"/>\n"
                            "  </camera>\n",
                            "version=\"2\" robot=\"nao-5\"")),
        "config.xml:4: <mount> roll_rad 1e+300 is outside [-0.5, 0.5] (a camera mount's roll)");
    expectErrorContains(parseError(document("  <offset pitch_rad=\"40\" yaw_rad=\"0\"/>\n")),
                        "<offset> pitch_rad 40 is outside [-1.2, 1.2]");
    expectErrorContains(parseError(document("  <calibration-placement x_mm=\"1e300\" y_mm=\"0\" "
                                            "heading_rad=\"0\"/>\n")),
                        "x_mm 1e+300 is outside [-10000, 10000] (off any field's carpet)");
    for (const char *date : {"2026-02-30T10:00:00Z", "2025-02-29T10:00:00Z", "2026-04-31T00:00:00Z"})
        EXPECT_EQ(parseError(document(std::string("  <provenance fit=\"x\" tool_version=\"1\" "
                                                  "date_utc=\"") +
                                      date + "\"/>\n")),
                  std::string("config.xml:3: <provenance> date_utc '") + date +
                      "' names a day its month does not have");
    EXPECT_TRUE(parseError(document("  <provenance fit=\"x\" tool_version=\"1\" "
                                    "date_utc=\"2028-02-29T10:00:00Z\"/>\n"))
                    .empty())
        << "29 February of a leap year exists";
    // The lens the documentation shows stays valid.
    EXPECT_TRUE(parseError(document(kLens)).empty()) << parseError(document(kLens));
}

TEST(RobotConfig, NumbersOnAttributeLinesOfMultiLineTags)
{
    const std::string xml = document(lines({
        "  <offset pitch_rad=\"0.6\"",
        "          yaw_rad=\"north\"/>",
    }));
    EXPECT_EQ(parseError(xml), "config.xml:4: <offset> attribute 'yaw_rad' is not a finite "
                               "number: 'north'");
}

TEST(RobotConfig, UnknownElementsAttributesAndTextAreRefused)
{
    EXPECT_EQ(parseError(document("  <colour-table/>\n")),
              "config.xml:3: unknown element <colour-table> in <hmanager-config>");
    EXPECT_EQ(parseError(document("  <offset pitch_rad=\"0.6\" yaw_rad=\"0\" roll_rad=\"0\"/>\n")),
              "config.xml:3: <offset> has unknown attribute 'roll_rad'");
    EXPECT_EQ(parseError(document("  <camera name=\"top\"><hologram/></camera>\n")),
              "config.xml:3: unknown element <hologram> in <camera name='top'>");
    // Version 2's mount: its roll is required, its standard error not negative, no other attribute;
    // and not in a version-1 file.
    const std::string v2 = "version=\"2\" robot=\"nao-5\"";
    EXPECT_EQ(parseError(document("  <camera name=\"top\"><mount/></camera>\n", v2)),
              "config.xml:3: <mount> is missing attribute 'roll_rad'");
    EXPECT_EQ(parseError(document("  <camera name=\"top\"><mount roll_rad=\"0.01\" yaw_rad=\"0\"/></camera>\n", v2)),
              "config.xml:3: <mount> has unknown attribute 'yaw_rad'");
    EXPECT_NE(parseError(document("  <camera name=\"top\"><mount roll_rad=\"0.01\" roll_std_rad=\"-1\"/></camera>\n", v2))
                  .find("roll_std_rad"),
              std::string::npos);
    EXPECT_EQ(parseError(document("  <camera name=\"top\"><mount roll_rad=\"0.01\"/></camera>\n")),
              "config.xml:3: <mount> in <camera name='top'> needs version 2 (the file says 1)");
    EXPECT_EQ(parseError(document("  <offset pitch_rad=\"0.6\" yaw_rad=\"0\"><x/></offset>\n")),
              "config.xml:3: unknown element <x> in <offset>");
    EXPECT_EQ(parseError(document("  <camera name=\"top\">fx=560</camera>\n")),
              "config.xml:3: <camera name='top'> holds unexpected text");
    EXPECT_EQ(parseError(document("", "version=\"1\" robot=\"nao-5\" team=\"x\"")),
              "config.xml:2: <hmanager-config> has unknown attribute 'team'");
}

TEST(RobotConfig, DistortionModelContradictionsAreRefused)
{
    std::string brown = document(kLens);
    brown.replace(brown.find("per-axis-radial"), 15, "brown");
    EXPECT_EQ(parseError(brown), "config.xml:6: <distortion> model brown shares k1..k3 between "
                                 "the axes, but k1v differs from k1u");
    std::string none = document(kLens);
    none.replace(none.find("per-axis-radial"), 15, "none");
    EXPECT_EQ(parseError(none), "config.xml:6: <distortion> model none has a non-zero "
                                "coefficient k1u");
    std::string unknown = document(kLens);
    unknown.replace(unknown.find("per-axis-radial"), 15, "fisheye");
    EXPECT_EQ(parseError(unknown), "config.xml:6: <distortion> unknown model 'fisheye' (expected "
                                   "none, per-axis-radial or brown)");
}

TEST(RobotConfig, ReferencesAndProvenanceAreChecked)
{
    const std::string digest = hm::sha256Hex("x");
    EXPECT_EQ(parseError(document("  <lut path=\"lut.bin\" sha256=\"ABC\"/>\n")),
              "config.xml:3: <lut> sha256 'ABC' is not 64 lower-case hexadecimal digits");
    for (const char *path : {"/etc/passwd", "../lut.bin", "a/../../b", ".."})
        EXPECT_EQ(parseError(document(std::string("  <landmark-profiles path=\"") + path +
                                      "\" sha256=\"" + digest + "\"/>\n")),
                  std::string("config.xml:3: <landmark-profiles> path '") + path +
                      "' must be relative to the configuration's folder and must not contain "
                      "'..'");
    EXPECT_TRUE(parseError(document("  <lut path=\"a..b/c.bin\" sha256=\"" + digest + "\"/>\n"))
                    .empty());
    for (const char *date : {"2026-12-14 10:00:00", "2026-12-14T10:00:00+01:00",
                             "2026-13-01T00:00:00Z", "yesterday", "2026-12-14T10:00:00.Z"})
        EXPECT_EQ(parseError(document(std::string("  <provenance fit=\"x\" tool_version=\"1\" "
                                                  "date_utc=\"") +
                                      date + "\"/>\n")),
                  std::string("config.xml:3: <provenance> date_utc '") + date +
                      "' is not a UTC time like 2026-12-14T10:00:00Z");
    EXPECT_EQ(parseError(document("  <provenance fit=\"x\" tool_version=\"1\" "
                                  "date_utc=\"2026-12-14T10:00:00Z\">\n"
                                  "    <imageset sha256=\"123\"/>\n  </provenance>\n")),
              "config.xml:4: <imageset> sha256 '123' is not 64 lower-case hexadecimal digits");
}

TEST(RobotConfig, ValidateRefusesWhatTheReaderWouldRefuse)
{
    RobotConfig config = fullConfig();
    ASSERT_TRUE(config.validate());

    RobotConfig nan_fx = config;
    nan_fx.top.lens->intrinsics.fx = std::numeric_limits<double>::quiet_NaN();
    const hm::Status nan_status = nan_fx.validate();
    ASSERT_FALSE(nan_status);
    expectErrorContains(nan_status.message(), "<intrinsics> attribute 'fx_px' is not a finite number");

    RobotConfig wrong_count = config;
    wrong_count.bottom.pitch_profile->degree = 2;
    expectErrorContains(wrong_count.validate().message(),
                        "<pitch-profile> has 4 coefficients; degree 2 needs 3");

    RobotConfig extra_std = config;
    extra_std.bottom.pitch_profile->std_errors.push_back(1.0);
    expectErrorContains(extra_std.validate().message(),
                        "camera bottom: pitch profile has 5 std errors for 4 coefficients");

    RobotConfig few_std = config;
    few_std.bottom.pitch_profile->std_errors.pop_back();
    expectErrorContains(few_std.validate().message(), "has std_error on 3 of 4 coefficients");

    RobotConfig no_robot = config;
    no_robot.robot_id.clear();
    expectErrorContains(no_robot.validate().message(), "has an empty attribute 'robot'");

    RobotConfig infinite_figure = config;
    infinite_figure.provenance[0].figures["bad"] = std::numeric_limits<double>::infinity();
    expectErrorContains(infinite_figure.validate().message(),
                        "<figure name='bad'> attribute 'value' is not a finite number: 'inf'");
}

TEST_F(RobotConfigFileTest, ReadOfMissingFileIsAnError)
{
    const std::string path = (m_dir / "nope.xml").string();
    const hm::Result<RobotConfig> config = RobotConfig::read(path);
    ASSERT_FALSE(config);
    expectErrorContains(config.message(), path + ": cannot open");
}

TEST_F(RobotConfigFileTest, ReadErrorsNameThePath)
{
    const fs::path path = m_dir / "config.xml";
    writeText(path, document("  <camera name=\"left\"/>\n"));
    const hm::Result<RobotConfig> config = RobotConfig::read(path.string());
    ASSERT_FALSE(config);
    expectErrorContains(config.message(), path.string() + ":3: <camera name='left'>");
}

// ---- writing ------------------------------------------------------------------------------------

TEST_F(RobotConfigFileTest, WriteThenReadRoundTripsAndReplaces)
{
    const fs::path path = m_dir / "config.xml";
    RobotConfig config = fullConfig();
    ASSERT_TRUE(config.write(path.string()));
    EXPECT_EQ(readText(path), config.toXml());
    const hm::Result<RobotConfig> back = RobotConfig::read(path.string());
    ASSERT_TRUE(back) << back.message();
    expectSameConfig(config, *back);

    config.robot_id = "nao-6";
    ASSERT_TRUE(config.write(path.string()));
    EXPECT_EQ(RobotConfig::read(path.string())->robot_id, "nao-6");
    EXPECT_TRUE(otherFiles("config.xml").empty());
    EXPECT_EQ(fs::status(path).permissions() & fs::perms::others_read, fs::perms::others_read);
}

TEST_F(RobotConfigFileTest, InvalidConfigIsNotWritten)
{
    const fs::path path = m_dir / "config.xml";
    RobotConfig config = fullConfig();
    ASSERT_TRUE(config.write(path.string()));
    const std::string before = readText(path);

    config.bottom.pitch_profile->degree = 9;
    const hm::Status status = config.write(path.string());
    ASSERT_FALSE(status);
    expectErrorContains(status.message(), path.string() + ": refusing to write an invalid "
                                                          "configuration");
    expectErrorContains(status.message(), "degree 9 is above the maximum 8");
    EXPECT_EQ(readText(path), before);
    EXPECT_TRUE(otherFiles("config.xml").empty());
}

TEST_F(RobotConfigFileTest, WriteBelowAFileFails)
{
    writeText(m_dir / "not-a-folder", "x");
    const std::string path = (m_dir / "not-a-folder" / "config.xml").string();
    const hm::Status status = fullConfig().write(path);
    ASSERT_FALSE(status);
    expectErrorContains(status.message(), path + ": cannot create a temporary file");
    EXPECT_EQ(readText(m_dir / "not-a-folder"), "x");
}

TEST_F(RobotConfigFileTest, FailedWriteInReadOnlyFolderKeepsTheOldFile)
{
    const fs::path path = m_dir / "config.xml";
    ASSERT_TRUE(fullConfig().write(path.string()));
    const std::string before = readText(path);

    fs::permissions(m_dir, fs::perms::owner_read | fs::perms::owner_exec);
    if (::access(m_dir.c_str(), W_OK) == 0) {
        fs::permissions(m_dir, fs::perms::owner_all);
        GTEST_SKIP() << "running with permission to write into read-only folders (root?); "
                        "FailedWriteThatRunsOutOfSpaceKeepsTheOldFile covers the same";
    }
    RobotConfig changed = fullConfig();
    changed.robot_id = "changed";
    const hm::Status status = changed.write(path.string());
    fs::permissions(m_dir, fs::perms::owner_all);
    ASSERT_FALSE(status);
    expectErrorContains(status.message(), path.string());
    EXPECT_EQ(readText(path), before);
    EXPECT_TRUE(otherFiles("config.xml").empty());
}

TEST_F(RobotConfigFileTest, FailedWriteThatRunsOutOfSpaceKeepsTheOldFile)
{
    // A file size limit makes write() fail half-way through the temporary file, like a full
    // disk, and works for root too. SIGXFSZ would kill the process; ignored, write() says EFBIG.
    const fs::path path = m_dir / "config.xml";
    RobotConfig small;
    small.robot_id = "nao-5";
    ASSERT_TRUE(small.write(path.string()));
    const std::string before = readText(path);
    ASSERT_LT(before.size(), 512u);

    rlimit old_limit{};
    ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old_limit), 0);
    rlimit limit = old_limit;
    limit.rlim_cur = 512;
    void (*old_handler)(int) = std::signal(SIGXFSZ, SIG_IGN);
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limit), 0);
    const hm::Status status = fullConfig().write(path.string());
    ::setrlimit(RLIMIT_FSIZE, &old_limit);
    std::signal(SIGXFSZ, old_handler);

    ASSERT_FALSE(status);
    expectErrorContains(status.message(), path.string() + ": writing the temporary file failed");
    EXPECT_EQ(readText(path), before);
    EXPECT_TRUE(otherFiles("config.xml").empty());
}

// ---- schema -------------------------------------------------------------------------------------

TEST_F(RobotConfigFileTest, WrittenFilesValidateAgainstTheSchema)
{
    if (!haveXmllint())
        GTEST_SKIP() << "xmllint is not installed (apt-get install libxml2-utils)";

    RobotConfig bare;
    bare.robot_id = "nao-1";
    RobotConfig bottom_profile = bare;
    PitchProfile p;
    p.coefficients = {0.5};
    bottom_profile.bottom.pitch_profile = p;
    RobotConfig provenance_only = bare;
    provenance_only.provenance.push_back(
        hm::Provenance{"offset", "0.1.0", "2026-12-14T10:00:00.5Z", {}, {}});

    int n = 0;
    for (const RobotConfig &config : {fullConfig(), bare, bottom_profile, provenance_only}) {
        const fs::path path = m_dir / ("config" + std::to_string(n++) + ".xml");
        ASSERT_TRUE(config.write(path.string()));
        std::string log;
        EXPECT_EQ(xmllint(path, log), 0) << log << "\n" << readText(path);
    }
}

TEST_F(RobotConfigFileTest, SchemaIsStrict)
{
    if (!haveXmllint())
        GTEST_SKIP() << "xmllint is not installed (apt-get install libxml2-utils)";

    const std::string valid = document(kLens);
    const fs::path good = m_dir / "good.xml";
    writeText(good, valid);
    std::string log;
    ASSERT_EQ(xmllint(good, log), 0) << log;
    ASSERT_TRUE(parseError(valid).empty());

    // Each of these is refused by the reader as well as by the schema.
    const std::string bad_documents[] = {
        document(kLens + "  <colour-table/>\n"),
        document("  <offset pitch_rad=\"0.6\" yaw_rad=\"0\" roll_rad=\"0\"/>\n"),
        document("  <offset pitch_rad=\"nan\" yaw_rad=\"0\"/>\n"),
        document(kLens + kLens),
        document("  <camera name=\"left\"/>\n"),
        document("", "version=\"5\" robot=\"nao-5\""),
        document(lensWith("      <sweep-fy fy_px=\"-560\" fy_std_px=\"0.5\"/>\n"), "version=\"4\" robot=\"nao-5\""),
        document("  <camera name=\"top\"><mount roll_rad=\"0.01\" roll_std_rad=\"-1\"/></camera>\n",
                 "version=\"2\" robot=\"nao-5\""),
        profileDocument(kProfileAttributes,
                        kThreeCoefficients + "      <covariance values=\"1e-6 0 nan 1e-6 0 4e-6\"/>\n",
                        "version=\"3\" robot=\"nao-5\""),
        profileDocument("form=\"polynomial\" degree=\"9\" centre_rad=\"0\" scale_rad=\"1\" "
                        "min_alpha_rad=\"0\" max_alpha_rad=\"1\"",
                        kThreeCoefficients),
        document("  <lut path=\"lut.bin\" sha256=\"ABC\"/>\n"),
    };
    int n = 0;
    for (const std::string &xml : bad_documents) {
        const fs::path path = m_dir / ("bad" + std::to_string(n++) + ".xml");
        writeText(path, xml);
        EXPECT_NE(xmllint(path, log), 0) << "schema accepted:\n" << xml;
        EXPECT_FALSE(parseError(xml).empty()) << "reader accepted:\n" << xml;
    }
}

// ---- SHA-256 ------------------------------------------------------------------------------------

TEST(Sha256, Fips180Vectors)
{
    EXPECT_EQ(hm::sha256Hex("abc"),
              "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(hm::sha256Hex(""),
              "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(hm::sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    EXPECT_EQ(hm::sha256Hex(std::string(1000000, 'a')),
              "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, PaddingBoundaries)
{
    // 55, 56 and 64 bytes: the length does or does not fit beside the padding in the last block.
    EXPECT_EQ(hm::sha256Hex(std::string(55, 'a')),
              "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
    EXPECT_EQ(hm::sha256Hex(std::string(56, 'a')),
              "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
    EXPECT_EQ(hm::sha256Hex(std::string(64, 'a')),
              "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
}

TEST_F(RobotConfigFileTest, Sha256FileMatchesTheBytes)
{
    const fs::path path = m_dir / "data.bin";
    std::string bytes;
    for (int i = 0; i < 200000; ++i)
        bytes += static_cast<char>(i * 31 % 251);
    writeText(path, bytes);
    const hm::Result<std::string> digest = hm::sha256File(path.string());
    ASSERT_TRUE(digest) << digest.message();
    EXPECT_EQ(*digest, hm::sha256Hex(bytes));

    const hm::Result<std::string> missing = hm::sha256File((m_dir / "none").string());
    ASSERT_FALSE(missing);
    expectErrorContains(missing.message(), "none: cannot open");
    EXPECT_FALSE(hm::sha256File(m_dir.string()));
}

TEST_F(RobotConfigFileTest, Sha256ImageSetDigestCoversManifestAndFrames)
{
    const std::string dir = (m_dir / "set").string();
    auto writer = hm::ImageSetWriter::create(dir, "spl2012", "nao-5");
    ASSERT_TRUE(writer) << writer.message();
    for (int i = 0; i < 2; ++i) {
        hm::FrameInfo info;
        info.format = hm::ImageFormat::Yuyv;
        info.head.pitch_rad = 0.1 * i;
        ASSERT_TRUE(writer->addFrame(info, cv::Mat(4, 8, CV_8UC2, cv::Scalar(16 + i, 128))));
    }
    const auto set = writer->finish();
    ASSERT_TRUE(set) << set.message();

    const hm::Result<std::string> digest = hm::imageSetDigest(dir);
    ASSERT_TRUE(digest) << digest.message();
    // Manifest bytes, then each frame's bytes in manifest order, as docs/config.md says.
    const fs::path frame1 = fs::path(dir) / set->frames[1].file;
    EXPECT_EQ(*digest, hm::sha256Hex(readText(fs::path(dir) / "manifest.xml") +
                                     readText(fs::path(dir) / set->frames[0].file) +
                                     readText(frame1)));
    EXPECT_EQ(*hm::imageSetDigest(dir), *digest);

    // One frame byte changed: another digest. Changed back: the same again.
    const std::string original = readText(frame1);
    std::string changed = original;
    changed[5] = static_cast<char>(changed[5] ^ 1);
    writeText(frame1, changed);
    const hm::Result<std::string> after = hm::imageSetDigest(dir);
    ASSERT_TRUE(after) << after.message();
    EXPECT_NE(*after, *digest);
    writeText(frame1, original);
    EXPECT_EQ(*hm::imageSetDigest(dir), *digest);

    const hm::Result<std::string> none = hm::imageSetDigest((m_dir / "no-set").string());
    ASSERT_FALSE(none);
    expectErrorContains(none.message(), "no-set");
}

TEST_F(RobotConfigFileTest, ImageSetDigestsHashEachSetOnceAndKeepNoFailure)
{
    const std::string dir = (m_dir / "set").string();
    hm::ImageSetDigests digests;
    // Not there yet: the failure is reported and not remembered.
    ASSERT_FALSE(digests.of(dir));
    auto writer = hm::ImageSetWriter::create(dir, "spl2012", "nao-5");
    ASSERT_TRUE(writer) << writer.message();
    hm::FrameInfo info;
    info.format = hm::ImageFormat::Yuyv;
    ASSERT_TRUE(writer->addFrame(info, cv::Mat(4, 8, CV_8UC2, cv::Scalar(16, 128))));
    const auto set = writer->finish();
    ASSERT_TRUE(set) << set.message();
    const hm::Result<std::string> first = digests.of(dir);
    ASSERT_TRUE(first) << first.message();
    EXPECT_EQ(*first, *hm::imageSetDigest(dir));
    // Asked again in the same run, the set is not read again: the frame changed in between
    // does not show (a run hashes its input once, as it read it).
    const fs::path frame = fs::path(dir) / set->frames[0].file;
    std::string bytes = readText(frame);
    bytes[3] = static_cast<char>(bytes[3] ^ 1);
    writeText(frame, bytes);
    EXPECT_EQ(*digests.of(dir), *first);
    EXPECT_NE(*hm::imageSetDigest(dir), *first);
}

TEST_F(RobotConfigFileTest, DocumentedExampleIsValid)
{
    // docs/config.md's example must stay a file that both the reader and the schema accept.
    const std::string doc = readText(fs::path(HM_SOURCE_DIR) / "docs" / "config.md");
    const std::size_t begin = doc.find("```xml\n");
    ASSERT_NE(begin, std::string::npos);
    const std::size_t end = doc.find("```", begin + 7);
    ASSERT_NE(end, std::string::npos);
    const std::string example = doc.substr(begin + 7, end - begin - 7);

    const hm::Result<RobotConfig> config = RobotConfig::parse(example, "docs/config.md example");
    ASSERT_TRUE(config) << config.message();
    EXPECT_EQ(config->robot_id, "nao-5");
    ASSERT_TRUE(config->bottom.pitch_profile);
    EXPECT_EQ(config->bottom.pitch_profile->coefficients.size(), 3u);

    if (!haveXmllint())
        GTEST_SKIP() << "xmllint is not installed (apt-get install libxml2-utils)";
    const fs::path path = m_dir / "example.xml";
    writeText(path, example);
    std::string log;
    EXPECT_EQ(xmllint(path, log), 0) << log;
}
