#include "hm/core/imageset.h"

#include "hm/core/units.h"
#include "hm/core/yuyv.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

namespace fs = std::filesystem;
using hm::CameraId;
using hm::FrameInfo;
using hm::ImageFormat;
using hm::ImageSet;
using hm::ImageSetWriter;
using hm::Purpose;

namespace {

/// A fresh folder per test, removed afterwards.
class ImageSetTest : public ::testing::Test
{
protected:
    void SetUp() override
    {
        static std::atomic<int> counter{0};
        m_root = fs::temp_directory_path() /
                 ("hm_imageset_test_" + std::to_string(::getpid()) + "_" +
                  std::to_string(counter++));
        fs::remove_all(m_root);
        fs::create_directories(m_root);
        m_dir = (m_root / "set").string();
    }
    void TearDown() override { fs::remove_all(m_root); }

    static void writeText(const fs::path &path, const std::string &text)
    {
        fs::create_directories(path.parent_path());
        std::ofstream(path, std::ios::binary) << text;
    }
    static std::string readText(const fs::path &path)
    {
        std::ifstream in(path, std::ios::binary);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    }

    /// A set folder with one real 8x6 PNG at frames/0000.png and a manifest whose frame element
    /// (on line 3) is `frame_attributes`.
    void writeManualSet(const std::string &frame_attributes, const std::string &root_attributes =
                                                                 "version=\"1\" field=\"spl2012\" "
                                                                 "robot=\"nao-7\"")
    {
        fs::create_directories(fs::path(m_dir) / "frames");
        cv::imwrite((fs::path(m_dir) / "frames" / "0000.png").string(),
                    cv::Mat(6, 8, CV_8UC3, cv::Scalar(10, 20, 30)));
        writeText(fs::path(m_dir) / "manifest.xml",
                  "<?xml version=\"1.0\"?>\n<imageset " + root_attributes + ">\n  <frame " +
                      frame_attributes + "/>\n</imageset>\n");
    }

    static std::string frameAttributes(const std::string &file = "frames/0000.png",
                                       const std::string &camera = "bottom",
                                       const std::string &purpose = "pitch-sweep",
                                       const std::string &format = "png",
                                       const std::string &size = "width=\"8\" height=\"6\"")
    {
        return "file=\"" + file + "\" camera=\"" + camera + "\" purpose=\"" + purpose +
               "\" format=\"" + format + "\" " + size +
               " head_yaw_rad=\"0\" head_pitch_rad=\"0.1\" camera_height_mm=\"480\" "
               "timestamp_s=\"1\"";
    }

    static cv::Mat gradient(int width, int height)
    {
        cv::Mat bgr(height, width, CV_8UC3);
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x)
                bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(static_cast<std::uint8_t>(x * 4),
                                                    static_cast<std::uint8_t>(y * 4),
                                                    static_cast<std::uint8_t>(128 + x - y));
        return bgr;
    }

    static FrameInfo frameInfo(CameraId camera, Purpose purpose, ImageFormat format, double pitch_rad)
    {
        FrameInfo info;
        info.camera = camera;
        info.purpose = purpose;
        info.format = format;
        info.head.pitch_rad = pitch_rad;
        info.head.yaw_rad = -pitch_rad / 3.0;
        info.camera_height_mm = 471.0 + pitch_rad;
        info.timestamp_s = 10.0 + pitch_rad;
        return info;
    }

    fs::path m_root;
    std::string m_dir;
};

void expectErrorContains(const std::string &message, const std::string &needle)
{
    EXPECT_NE(message.find(needle), std::string::npos)
        << "error \"" << message << "\" does not mention \"" << needle << "\"";
}

} // namespace

TEST(ImageSetNames, EveryPurposeAndFormatRoundTripsThroughItsName)
{
    for (Purpose p : {Purpose::PitchSweep, Purpose::Offset, Purpose::RadialSweep, Purpose::Colour,
                      Purpose::Validation, Purpose::Free})
        EXPECT_EQ(hm::purposeFromString(hm::toString(p)), p);
    for (ImageFormat f : {ImageFormat::Png, ImageFormat::Jpeg, ImageFormat::Yuyv})
        EXPECT_EQ(hm::imageFormatFromString(hm::toString(f)), f);
    EXPECT_EQ(hm::toString(Purpose::PitchSweep), "pitch-sweep");
    EXPECT_EQ(hm::toString(Purpose::RadialSweep), "radial-sweep");
    EXPECT_EQ(hm::toString(ImageFormat::Jpeg), "jpeg");
    EXPECT_FALSE(hm::purposeFromString("Pitch-Sweep"));
    EXPECT_FALSE(hm::imageFormatFromString("jpg"));
}

TEST_F(ImageSetTest, WriteReadRoundTripKeepsEveryFieldExactly)
{
    auto writer = ImageSetWriter::create(m_dir, "spl2020", "nao-42");
    ASSERT_TRUE(writer) << writer.message();

    // Doubles without a short decimal form: they survive only if written with full precision.
    FrameInfo a = frameInfo(CameraId::Bottom, Purpose::PitchSweep, ImageFormat::Png, 0.1 + 0.2);
    a.head.yaw_rad = -hm::kPi / 7.0;
    a.camera_height_mm = 1.0 / 3.0 * 1000.0;
    a.timestamp_s = 1.7e9 + 0.123456789;
    a.placement =
        hm::FramePlacement{{-1234.5678901234567, 1e-300, hm::kPi}, hm::PlacementKind::Nominal};
    FrameInfo b = frameInfo(CameraId::Top, Purpose::Validation, ImageFormat::Yuyv, -0.0);
    b.robot_id = "other-robot";
    b.placement = hm::FramePlacement{{1.0, -2.0, -0.5}, hm::PlacementKind::Measured};
    FrameInfo c = frameInfo(CameraId::Top, Purpose::Colour, ImageFormat::Jpeg, 0.5);

    const cv::Mat image = gradient(16, 12);
    ASSERT_TRUE(writer->addFrame(a, image));
    ASSERT_TRUE(writer->addFrame(b, hm::bgrToYuyv(image)));
    ASSERT_TRUE(writer->addFrame(c, image));
    auto written = writer->finish();
    ASSERT_TRUE(written) << written.message();
    EXPECT_EQ(written->frames[0].file, "frames/0000.png");
    EXPECT_EQ(written->frames[1].file, "frames/0001.yuyv");
    EXPECT_EQ(written->frames[2].file, "frames/0002.jpg");
    EXPECT_EQ(fs::file_size(fs::path(m_dir) / "frames/0001.yuyv"), 16u * 12u * 2u);
    EXPECT_FALSE(fs::exists(fs::path(m_dir) / "manifest.xml.tmp"));

    auto read = ImageSet::read(m_dir);
    ASSERT_TRUE(read) << read.message();
    EXPECT_EQ(read->dir, m_dir);
    EXPECT_EQ(read->field_preset, "spl2020");
    EXPECT_EQ(read->robot_id, "nao-42");
    ASSERT_EQ(read->frames.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
        const FrameInfo &w = written->frames[i];
        const FrameInfo &r = read->frames[i];
        SCOPED_TRACE("frame " + std::to_string(i));
        EXPECT_EQ(r.file, w.file);
        EXPECT_EQ(r.camera, w.camera);
        EXPECT_EQ(r.purpose, w.purpose);
        EXPECT_EQ(r.format, w.format);
        EXPECT_EQ(r.width, 16);
        EXPECT_EQ(r.height, 12);
        // Exact equality on purpose: the manifest must round-trip doubles bit for bit.
        EXPECT_EQ(r.head.yaw_rad, w.head.yaw_rad);
        EXPECT_EQ(r.head.pitch_rad, w.head.pitch_rad);
        EXPECT_EQ(std::signbit(r.head.pitch_rad), std::signbit(w.head.pitch_rad));
        EXPECT_EQ(r.camera_height_mm, w.camera_height_mm);
        EXPECT_EQ(r.timestamp_s, w.timestamp_s);
        EXPECT_EQ(r.robot_id, w.robot_id);
        ASSERT_EQ(r.placement.has_value(), w.placement.has_value());
        if (r.placement) {
            EXPECT_EQ(r.placement->placement.x_mm, w.placement->placement.x_mm);
            EXPECT_EQ(r.placement->placement.y_mm, w.placement->placement.y_mm);
            EXPECT_EQ(r.placement->placement.heading_rad, w.placement->placement.heading_rad);
            EXPECT_EQ(r.placement->kind, w.placement->kind);
        }
    }
    EXPECT_EQ(read->frames[0].robot_id, "nao-42") << "a frame without robot takes the set's";
    EXPECT_EQ(read->frames[1].robot_id, "other-robot");

    // Lossless formats give back the exact pixels; JPEG only close ones.
    auto png = read->loadBgr(read->frames[0]);
    ASSERT_TRUE(png) << png.message();
    EXPECT_EQ(cv::norm(*png, image, cv::NORM_INF), 0.0);
    auto raw = read->loadYuyv(read->frames[1]);
    ASSERT_TRUE(raw) << raw.message();
    EXPECT_EQ(raw->type(), CV_8UC2);
    EXPECT_EQ(cv::norm(*raw, hm::bgrToYuyv(image), cv::NORM_INF), 0.0);
    auto jpeg = read->loadBgr(read->frames[2]);
    ASSERT_TRUE(jpeg) << jpeg.message();
    EXPECT_LT(cv::norm(*jpeg, image, cv::NORM_L1) / image.total() / 3.0, 4.0);
}

TEST_F(ImageSetTest, LoadConvertsBetweenFormats)
{
    auto writer = ImageSetWriter::create(m_dir, "spl2012", "sim-01");
    ASSERT_TRUE(writer);
    const cv::Mat image = gradient(16, 12);
    ASSERT_TRUE(
        writer->addFrame(frameInfo(CameraId::Top, Purpose::Free, ImageFormat::Png, 0), image));
    ASSERT_TRUE(writer->addFrame(frameInfo(CameraId::Top, Purpose::Free, ImageFormat::Yuyv, 0),
                                 hm::bgrToYuyv(image)));
    auto set = writer->finish();
    ASSERT_TRUE(set);

    auto yuyv_from_png = set->loadYuyv(set->frames[0]);
    ASSERT_TRUE(yuyv_from_png) << yuyv_from_png.message();
    EXPECT_EQ(cv::norm(*yuyv_from_png, hm::bgrToYuyv(image), cv::NORM_INF), 0.0);
    auto bgr_from_yuyv = set->loadBgr(set->frames[1]);
    ASSERT_TRUE(bgr_from_yuyv) << bgr_from_yuyv.message();
    EXPECT_EQ(cv::norm(*bgr_from_yuyv, hm::yuyvToBgr(hm::bgrToYuyv(image)), cv::NORM_INF), 0.0);
}

TEST_F(ImageSetTest, HandWrittenManifestIsRead)
{
    writeManualSet(frameAttributes());
    auto set = ImageSet::read(m_dir);
    ASSERT_TRUE(set) << set.message();
    ASSERT_EQ(set->frames.size(), 1u);
    EXPECT_EQ(set->frames[0].robot_id, "nao-7");
    EXPECT_FALSE(set->frames[0].placement);
    EXPECT_TRUE(set->loadBgr(set->frames[0]));
}

TEST_F(ImageSetTest, MissingManifestIsAnError)
{
    fs::create_directories(m_dir);
    auto set = ImageSet::read(m_dir);
    ASSERT_FALSE(set);
    expectErrorContains(set.message(), "manifest.xml");
    auto nowhere = ImageSet::read((m_root / "does-not-exist").string());
    ASSERT_FALSE(nowhere);
    expectErrorContains(nowhere.message(), "does-not-exist");
}

TEST_F(ImageSetTest, MalformedXmlNamesFileAndLine)
{
    writeManualSet("file=frames/0000.png");
    auto set = ImageSet::read(m_dir);
    ASSERT_FALSE(set);
    expectErrorContains(set.message(), "manifest.xml:3:");
    expectErrorContains(set.message(), "malformed XML");
}

TEST_F(ImageSetTest, NewerVersionIsRefused)
{
    writeManualSet(frameAttributes(), "version=\"3\"");
    auto set = ImageSet::read(m_dir);
    ASSERT_FALSE(set);
    expectErrorContains(set.message(),
                        "manifest.xml: version 3 is newer than this hmanager supports (1)");
}

TEST_F(ImageSetTest, MissingOrBadVersionAndWrongRootAreRefused)
{
    writeManualSet(frameAttributes(), "field=\"spl2012\"");
    auto missing = ImageSet::read(m_dir);
    ASSERT_FALSE(missing);
    expectErrorContains(missing.message(), "manifest.xml:2:");
    expectErrorContains(missing.message(), "version");

    writeText(fs::path(m_dir) / "manifest.xml",
              "<?xml version=\"1.0\"?>\n<config version=\"1\"/>\n");
    auto wrong_root = ImageSet::read(m_dir);
    ASSERT_FALSE(wrong_root);
    expectErrorContains(wrong_root.message(), "manifest.xml:2:");
    expectErrorContains(wrong_root.message(), "<imageset>");
}

TEST_F(ImageSetTest, UnknownNamesAreRefusedWithLine)
{
    struct Case {
        std::string attributes;
        std::string needle;
    };
    const Case cases[] = {
        {frameAttributes("frames/0000.png", "middle"), "middle"},
        {frameAttributes("frames/0000.png", "top", "holiday"), "holiday"},
        {frameAttributes("frames/0000.png", "top", "free", "bmp"), "bmp"},
    };
    for (const Case &c : cases) {
        writeManualSet(c.attributes);
        auto set = ImageSet::read(m_dir);
        ASSERT_FALSE(set) << c.needle;
        expectErrorContains(set.message(), "manifest.xml:3:");
        expectErrorContains(set.message(), c.needle);
    }
}

TEST_F(ImageSetTest, MissingOrNonPositiveSizeIsRefused)
{
    const std::string sizes[] = {"height=\"6\"", "width=\"8\"", "width=\"0\" height=\"6\"",
                                 "width=\"8\" height=\"-6\"", "width=\"8px\" height=\"6\""};
    for (const std::string &size : sizes) {
        writeManualSet(frameAttributes("frames/0000.png", "top", "free", "png", size));
        auto set = ImageSet::read(m_dir);
        ASSERT_FALSE(set) << size;
        expectErrorContains(set.message(), "manifest.xml:3:");
    }
}

TEST_F(ImageSetTest, MissingOrNonNumericAngleIsRefused)
{
    writeManualSet("file=\"frames/0000.png\" camera=\"top\" purpose=\"free\" format=\"png\" "
                   "width=\"8\" height=\"6\" head_yaw_rad=\"0\" camera_height_mm=\"480\" "
                   "timestamp_s=\"0\"");
    auto missing = ImageSet::read(m_dir);
    ASSERT_FALSE(missing);
    expectErrorContains(missing.message(), "head_pitch_rad");

    writeManualSet("file=\"frames/0000.png\" camera=\"top\" purpose=\"free\" format=\"png\" "
                   "width=\"8\" height=\"6\" head_yaw_rad=\"0\" head_pitch_rad=\"0,5\" "
                   "camera_height_mm=\"480\" timestamp_s=\"0\"");
    auto comma = ImageSet::read(m_dir);
    ASSERT_FALSE(comma);
    expectErrorContains(comma.message(), "0,5");
}

// A reading no Nao can produce never reaches a fit (head pitch 1e300 crashed the extrinsic fit).
TEST_F(ImageSetTest, PhysicallyImpossibleReadingsAreRefusedWithTheLimit)
{
    struct Case {
        std::string reading;
        std::string needle;
    };
    const Case cases[] = {
        {"head_yaw_rad=\"1e300\" head_pitch_rad=\"0.1\" camera_height_mm=\"480\"",
         "head_yaw_rad=\"1e300\" is outside [-2.1857, 2.1857]"},
        {"head_yaw_rad=\"0\" head_pitch_rad=\"1e300\" camera_height_mm=\"480\"",
         "head_pitch_rad=\"1e300\" is outside [-0.772, 0.6149]"},
        {"head_yaw_rad=\"0\" head_pitch_rad=\"1e10\" camera_height_mm=\"480\"",
         "head pitch range"},
        {"head_yaw_rad=\"0\" head_pitch_rad=\"0.1\" camera_height_mm=\"-500\"",
         "camera_height_mm=\"-500\" is outside [300, 700]"},
        {"head_yaw_rad=\"0\" head_pitch_rad=\"0.1\" camera_height_mm=\"2000\"",
         "is outside [300, 700]"},
    };
    for (const Case &c : cases) {
        writeManualSet("file=\"frames/0000.png\" camera=\"top\" purpose=\"pitch-sweep\" "
                       "format=\"png\" width=\"8\" height=\"6\" " + c.reading +
                       " timestamp_s=\"0\"");
        auto set = ImageSet::read(m_dir);
        ASSERT_FALSE(set) << c.reading;
        expectErrorContains(set.message(), "manifest.xml:3:");
        expectErrorContains(set.message(), c.needle);
    }
    // Within the joint ranges' margin, and a height of 0 (not recorded), are read.
    writeManualSet("file=\"frames/0000.png\" camera=\"top\" purpose=\"colour\" format=\"png\" "
                   "width=\"8\" height=\"6\" head_yaw_rad=\"2.1\" head_pitch_rad=\"0.55\" "
                   "camera_height_mm=\"0\" timestamp_s=\"0\"");
    auto fine = ImageSet::read(m_dir);
    EXPECT_TRUE(fine) << fine.message();

    const std::string placements[] = {"x_mm=\"1e300\" y_mm=\"0\" heading_rad=\"0\"",
                                      "x_mm=\"0\" y_mm=\"-10001\" heading_rad=\"0\"",
                                      "x_mm=\"0\" y_mm=\"0\" heading_rad=\"1e300\""};
    for (const std::string &placement : placements) {
        writeText(fs::path(m_dir) / "manifest.xml",
                  "<?xml version=\"1.0\"?>\n<imageset version=\"1\">\n  <frame " +
                      frameAttributes() + ">\n    <placement " + placement +
                      " kind=\"nominal\"/>\n  </frame>\n</imageset>\n");
        auto set = ImageSet::read(m_dir);
        ASSERT_FALSE(set) << placement;
        expectErrorContains(set.message(), "manifest.xml:4: <placement>");
        expectErrorContains(set.message(), "is outside [");
    }
}

TEST_F(ImageSetTest, ASecondRootElementIsRefused)
{
    writeManualSet(frameAttributes());
    writeText(fs::path(m_dir) / "manifest.xml",
              readText(fs::path(m_dir) / "manifest.xml") + "<imageset version=\"1\"/>\n");
    auto set = ImageSet::read(m_dir);
    ASSERT_FALSE(set);
    expectErrorContains(set.message(), "manifest.xml:5: second root element <imageset>");
}

// "&#0;" became a NUL, and tinyxml2's C string cut the name there: "frames/0000.png&#0;x" read
// as frames/0000.png. Control characters have no place in a file name.
TEST_F(ImageSetTest, ControlCharactersInFileNamesAreRefused)
{
    writeManualSet(frameAttributes("frames/0000.png&#0;.txt"));
    auto nul = ImageSet::read(m_dir);
    ASSERT_FALSE(nul);
    expectErrorContains(nul.message(), "manifest.xml:3: character reference &#0;");
    writeManualSet(frameAttributes("frames/0000.png&#x1;"));
    EXPECT_FALSE(ImageSet::read(m_dir));
    writeManualSet(frameAttributes("frames/00&#10;00.png"));
    auto newline = ImageSet::read(m_dir);
    ASSERT_FALSE(newline);
    expectErrorContains(newline.message(), "manifest.xml:3: <frame> file name holds control "
                                           "character 10");
}

TEST_F(ImageSetTest, TheFileMustBeInTheDeclaredFormat)
{
    writeManualSet(frameAttributes());
    std::vector<unsigned char> jpeg;
    ASSERT_TRUE(cv::imencode(".jpg", gradient(8, 6), jpeg));
    const fs::path frame = fs::path(m_dir) / "frames" / "0000.png";
    writeText(frame, std::string(jpeg.begin(), jpeg.end()));
    auto set = ImageSet::read(m_dir);
    ASSERT_TRUE(set) << set.message();
    auto loaded = set->loadBgr(set->frames[0]);
    ASSERT_FALSE(loaded) << "a JPEG in a png frame was decoded";
    expectErrorContains(loaded.message(), "manifest says png, but the file is a jpeg");
    // The other way round, through loadYuyv's conversion as well.
    writeManualSet(frameAttributes("frames/0000.png", "bottom", "pitch-sweep", "jpeg"));
    auto as_jpeg = ImageSet::read(m_dir);
    ASSERT_TRUE(as_jpeg) << as_jpeg.message();
    auto png = as_jpeg->loadYuyv(as_jpeg->frames[0]);
    ASSERT_FALSE(png);
    expectErrorContains(png.message(), "manifest says jpeg, but the file is a png");
}

namespace {
std::uint32_t crc32(const unsigned char *data, std::size_t size)
{
    std::uint32_t crc = 0xffffffffu;
    for (std::size_t i = 0; i < size; ++i) {
        crc ^= data[i];
        for (int k = 0; k < 8; ++k)
            crc = crc & 1 ? (crc >> 1) ^ 0xedb88320u : crc >> 1;
    }
    return ~crc;
}
} // namespace

// A 100-byte PNG declaring 30000x30000 was decoded into 2.7 GB before its size was compared.
TEST_F(ImageSetTest, AFrameDeclaringAnotherSizeIsRefusedBeforeDecoding)
{
    writeManualSet(frameAttributes());
    const fs::path frame = fs::path(m_dir) / "frames" / "0000.png";
    std::string png = readText(frame);
    for (int at : {16, 20}) { // IHDR width, height: 30000 big-endian
        png[std::size_t(at)] = 0;
        png[std::size_t(at) + 1] = 0;
        png[std::size_t(at) + 2] = char(30000 >> 8);
        png[std::size_t(at) + 3] = char(30000 & 0xff);
    }
    const std::uint32_t crc =
        crc32(reinterpret_cast<const unsigned char *>(png.data()) + 12, 17); // "IHDR" + 13 bytes
    for (int k = 0; k < 4; ++k)
        png[std::size_t(29 + k)] = char(crc >> (24 - 8 * k));
    writeText(frame, png);
    auto set = ImageSet::read(m_dir);
    ASSERT_TRUE(set) << set.message();
    auto loaded = set->loadBgr(set->frames[0]);
    ASSERT_FALSE(loaded);
    expectErrorContains(loaded.message(), "declares 30000x30000 in its header, manifest says 8x6");

    std::vector<unsigned char> jpeg;
    ASSERT_TRUE(cv::imencode(".jpg", gradient(16, 6), jpeg));
    writeText(frame, std::string(jpeg.begin(), jpeg.end()));
    writeManualSet(frameAttributes("frames/0000.png", "bottom", "pitch-sweep", "jpeg"));
    writeText(frame, std::string(jpeg.begin(), jpeg.end()));
    auto jpeg_set = ImageSet::read(m_dir);
    ASSERT_TRUE(jpeg_set) << jpeg_set.message();
    auto jpeg_loaded = jpeg_set->loadBgr(jpeg_set->frames[0]);
    ASSERT_FALSE(jpeg_loaded);
    expectErrorContains(jpeg_loaded.message(), "declares 16x6 in its header, manifest says 8x6");
}

// tinyxml2 checks every attribute against those before it: 200,000 on one frame took 84 s. The
// count is capped before tinyxml2 parses, by one linear pass.
TEST_F(ImageSetTest, TheAttributesOfAnElementAreCapped)
{
    std::string many;
    for (int i = 0; i < 90; ++i)
        many += " x" + std::to_string(i) + "=\"1\"";
    writeManualSet(frameAttributes() + many); // 10 + 90 = 100: the limit itself is fine
    auto at_limit = ImageSet::read(m_dir);
    EXPECT_TRUE(at_limit) << at_limit.message();

    writeManualSet(frameAttributes() + many + " y=\"'>'\"");
    auto over = ImageSet::read(m_dir);
    ASSERT_FALSE(over);
    EXPECT_EQ(over.message(), (fs::path(m_dir) / "manifest.xml").string() +
                                  ":3: an element has more than 100 attributes (the limit of "
                                  "every hmanager format)");

    std::string flood;
    for (int i = 0; i < 200000; ++i)
        flood += " u" + std::to_string(i) + "=\"1\"";
    writeManualSet(frameAttributes() + flood);
    auto flooded = ImageSet::read(m_dir);
    ASSERT_FALSE(flooded);
    expectErrorContains(flooded.message(), "more than 100 attributes");
}

TEST_F(ImageSetTest, MissingFrameFileIsRefused)
{
    writeManualSet(frameAttributes("frames/0003.png"));
    auto set = ImageSet::read(m_dir);
    ASSERT_FALSE(set);
    expectErrorContains(set.message(), "manifest.xml:3:");
    expectErrorContains(set.message(), "frames/0003.png");
}

TEST_F(ImageSetTest, PathsLeavingTheFolderAreRefused)
{
    // The targets exist, so only the path rule can refuse them.
    cv::imwrite((m_root / "x.png").string(), cv::Mat(6, 8, CV_8UC3, cv::Scalar(0, 0, 0)));
    const std::string outside = (m_root / "x.png").string();

    for (const std::string &file : {std::string("../x.png"), std::string("frames/../../x.png"),
                                    outside}) {
        writeManualSet(frameAttributes(file));
        auto set = ImageSet::read(m_dir);
        ASSERT_FALSE(set) << file;
        expectErrorContains(set.message(), "manifest.xml:3:");
        expectErrorContains(set.message(), file);
    }

    // A symlink inside the folder that points outside it.
    writeManualSet(frameAttributes("frames/link.png"));
    fs::create_symlink(m_root / "x.png", fs::path(m_dir) / "frames" / "link.png");
    auto via_link = ImageSet::read(m_dir);
    ASSERT_FALSE(via_link);
    expectErrorContains(via_link.message(), "frames/link.png");
    expectErrorContains(via_link.message(), "outside");

    // A symlink that stays inside is fine.
    fs::create_symlink("0000.png", fs::path(m_dir) / "frames" / "inside.png");
    writeManualSet(frameAttributes("frames/inside.png"));
    EXPECT_TRUE(ImageSet::read(m_dir));

    // A sibling folder whose name merely starts with the set's name is still outside.
    fs::create_directories(m_root / "set2");
    cv::imwrite((m_root / "set2" / "y.png").string(), cv::Mat(6, 8, CV_8UC3, cv::Scalar(0)));
    fs::create_symlink(m_root / "set2", fs::path(m_dir) / "frames" / "sub");
    writeManualSet(frameAttributes("frames/sub/y.png"));
    EXPECT_FALSE(ImageSet::read(m_dir));
}

TEST_F(ImageSetTest, LoadRefusesPathsOutsideEvenForHandMadeFrameInfo)
{
    cv::imwrite((m_root / "x.png").string(), cv::Mat(6, 8, CV_8UC3, cv::Scalar(0, 0, 0)));
    ImageSet set;
    set.dir = m_dir;
    fs::create_directories(m_dir);
    FrameInfo frame;
    frame.file = "../x.png";
    frame.width = 8;
    frame.height = 6;
    auto loaded = set.loadBgr(frame);
    ASSERT_FALSE(loaded);
    expectErrorContains(loaded.message(), "../x.png");
}

TEST_F(ImageSetTest, DuplicateFrameFileIsRefused)
{
    fs::create_directories(fs::path(m_dir) / "frames");
    cv::imwrite((fs::path(m_dir) / "frames" / "0000.png").string(),
                cv::Mat(6, 8, CV_8UC3, cv::Scalar(0)));
    writeText(fs::path(m_dir) / "manifest.xml",
              "<?xml version=\"1.0\"?>\n<imageset version=\"1\">\n  <frame " + frameAttributes() +
                  "/>\n  <frame " + frameAttributes("frames/./0000.png") + "/>\n</imageset>\n");
    auto set = ImageSet::read(m_dir);
    ASSERT_FALSE(set);
    expectErrorContains(set.message(), "manifest.xml:4:");
    expectErrorContains(set.message(), "line 3");
}

TEST_F(ImageSetTest, DecodedSizeDifferentFromManifestIsAnError)
{
    fs::create_directories(fs::path(m_dir) / "frames");
    cv::imwrite((fs::path(m_dir) / "frames" / "0003.png").string(),
                cv::Mat(240, 320, CV_8UC3, cv::Scalar(1, 2, 3)));
    writeManualSet(frameAttributes("frames/0003.png", "top", "free", "png",
                                   "width=\"640\" height=\"480\""));
    auto set = ImageSet::read(m_dir);
    ASSERT_TRUE(set) << set.message();
    auto loaded = set->loadBgr(set->frames[0]);
    ASSERT_FALSE(loaded);
    // The header says so before anything is decoded.
    expectErrorContains(loaded.message(),
                        "frames/0003.png declares 320x240 in its header, manifest says 640x480");
    EXPECT_FALSE(set->loadYuyv(set->frames[0]));
}

TEST_F(ImageSetTest, YuyvFileOfWrongByteSizeIsAnError)
{
    writeManualSet(frameAttributes("frames/0000.yuyv", "top", "free", "yuyv"));
    writeText(fs::path(m_dir) / "frames" / "0000.yuyv", std::string(8 * 6 * 2 - 1, '\x80'));
    auto set = ImageSet::read(m_dir);
    ASSERT_TRUE(set) << set.message();
    auto loaded = set->loadYuyv(set->frames[0]);
    ASSERT_FALSE(loaded);
    expectErrorContains(loaded.message(), "frames/0000.yuyv");
    expectErrorContains(loaded.message(), "95 bytes");
    EXPECT_FALSE(set->loadBgr(set->frames[0]));

    writeText(fs::path(m_dir) / "frames" / "0000.yuyv", std::string(8 * 6 * 2, '\x80'));
    auto good = set->loadBgr(set->frames[0]);
    ASSERT_TRUE(good) << good.message();
    EXPECT_EQ(good->type(), CV_8UC3);
}

TEST_F(ImageSetTest, OddYuyvWidthIsRefusedInTheManifest)
{
    writeManualSet(frameAttributes("frames/0000.png", "top", "free", "yuyv",
                                   "width=\"7\" height=\"6\""));
    auto set = ImageSet::read(m_dir);
    ASSERT_FALSE(set);
    expectErrorContains(set.message(), "manifest.xml:3:");
}

TEST_F(ImageSetTest, CorruptImageIsAnError)
{
    writeManualSet(frameAttributes());
    const fs::path frame = fs::path(m_dir) / "frames" / "0000.png";
    const std::string bytes = readText(frame);
    writeText(frame, bytes.substr(0, bytes.size() / 2));
    auto set = ImageSet::read(m_dir);
    ASSERT_TRUE(set) << set.message();
    auto loaded = set->loadBgr(set->frames[0]);
    ASSERT_FALSE(loaded);
    expectErrorContains(loaded.message(), "frames/0000.png");

    writeText(frame, "not an image at all");
    EXPECT_FALSE(set->loadBgr(set->frames[0]));
}

TEST_F(ImageSetTest, CreateRefusesAnExistingSetUnlessOverwrite)
{
    {
        auto writer = ImageSetWriter::create(m_dir, "spl2012", "sim-01");
        ASSERT_TRUE(writer);
        for (int i = 0; i < 3; ++i)
            ASSERT_TRUE(writer->addFrame(
                frameInfo(CameraId::Bottom, Purpose::Free, ImageFormat::Png, 0), gradient(8, 6)));
        ASSERT_TRUE(writer->finish());
    }
    writeText(fs::path(m_dir) / "truth.xml", "<truth/>");

    auto again = ImageSetWriter::create(m_dir, "spl2012", "sim-01");
    ASSERT_FALSE(again);
    expectErrorContains(again.message(), "manifest.xml");
    EXPECT_TRUE(ImageSet::read(m_dir)) << "a refused create must leave the old set intact";

    auto replaced = ImageSetWriter::create(m_dir, "spl2012", "sim-01", true);
    ASSERT_TRUE(replaced) << replaced.message();
    EXPECT_FALSE(fs::exists(fs::path(m_dir) / "frames" / "0002.png"))
        << "old frames must not linger in a replaced set";
    EXPECT_TRUE(fs::exists(fs::path(m_dir) / "truth.xml")) << "truth.xml belongs to its writer";
    ASSERT_TRUE(replaced->addFrame(frameInfo(CameraId::Top, Purpose::Free, ImageFormat::Png, 0),
                                   gradient(8, 6)));
    ASSERT_TRUE(replaced->finish());
    auto set = ImageSet::read(m_dir);
    ASSERT_TRUE(set);
    EXPECT_EQ(set->frames.size(), 1u);
}

TEST_F(ImageSetTest, CreateRefusesNonEmptyFramesFolder)
{
    writeText(fs::path(m_dir) / "frames" / "stray.png", "x");
    auto writer = ImageSetWriter::create(m_dir, "spl2012", "sim-01");
    ASSERT_FALSE(writer);
    expectErrorContains(writer.message(), "frames");
}

TEST_F(ImageSetTest, AddFrameChecksImageType)
{
    auto writer = ImageSetWriter::create(m_dir, "spl2012", "sim-01");
    ASSERT_TRUE(writer);
    const hm::Status grey =
        writer->addFrame(frameInfo(CameraId::Top, Purpose::Free, ImageFormat::Png, 0),
                         cv::Mat(6, 8, CV_8UC1, cv::Scalar(0)));
    ASSERT_FALSE(grey);
    expectErrorContains(grey.message(), "CV_8UC3");
    const hm::Status bgr_as_yuyv = writer->addFrame(
        frameInfo(CameraId::Top, Purpose::Free, ImageFormat::Yuyv, 0), gradient(8, 6));
    ASSERT_FALSE(bgr_as_yuyv);
    expectErrorContains(bgr_as_yuyv.message(), "CV_8UC2");
    const hm::Status odd =
        writer->addFrame(frameInfo(CameraId::Top, Purpose::Free, ImageFormat::Yuyv, 0),
                         cv::Mat(6, 7, CV_8UC2, cv::Scalar(0, 0)));
    ASSERT_FALSE(odd);
    const hm::Status empty =
        writer->addFrame(frameInfo(CameraId::Top, Purpose::Free, ImageFormat::Png, 0), cv::Mat());
    ASSERT_FALSE(empty);
    EXPECT_TRUE(writer->set().frames.empty()) << "refused frames are not recorded";

    FrameInfo nan = frameInfo(CameraId::Top, Purpose::Free, ImageFormat::Png, 0);
    nan.head.pitch_rad = std::nan("");
    EXPECT_FALSE(writer->addFrame(nan, gradient(8, 6)));
}

TEST_F(ImageSetTest, FailedManifestWriteKeepsTheOldManifest)
{
    auto writer = ImageSetWriter::create(m_dir, "spl2012", "sim-01");
    ASSERT_TRUE(writer);
    ASSERT_TRUE(writer->addFrame(frameInfo(CameraId::Top, Purpose::Free, ImageFormat::Png, 0),
                                 gradient(8, 6)));
    auto set = writer->finish();
    ASSERT_TRUE(set);
    const std::string before = readText(fs::path(m_dir) / "manifest.xml");

    // A directory where the temporary file must go makes the write fail before the rename.
    fs::create_directories(fs::path(m_dir) / "manifest.xml.tmp");
    ImageSet changed = *set;
    changed.robot_id = "changed";
    const hm::Status status = changed.writeManifest();
    ASSERT_FALSE(status);
    expectErrorContains(status.message(), "manifest.xml.tmp");
    EXPECT_EQ(readText(fs::path(m_dir) / "manifest.xml"), before);

    fs::remove(fs::path(m_dir) / "manifest.xml.tmp");
    ASSERT_TRUE(changed.writeManifest());
    EXPECT_EQ(ImageSet::read(m_dir)->robot_id, "changed");
}

TEST_F(ImageSetTest, SummarizeCountsAndReportsProblems)
{
    auto writer = ImageSetWriter::create(m_dir, "spl2012", "sim-01");
    ASSERT_TRUE(writer);
    const cv::Mat image = gradient(16, 12);
    ASSERT_TRUE(writer->addFrame(
        frameInfo(CameraId::Bottom, Purpose::PitchSweep, ImageFormat::Png, 0.2), image));
    ASSERT_TRUE(writer->addFrame(
        frameInfo(CameraId::Bottom, Purpose::PitchSweep, ImageFormat::Png, 0.4), image));
    ASSERT_TRUE(writer->addFrame(
        frameInfo(CameraId::Top, Purpose::Offset, ImageFormat::Yuyv, -0.3), hm::bgrToYuyv(image)));
    ASSERT_TRUE(writer->addFrame(
        frameInfo(CameraId::Top, Purpose::Validation, ImageFormat::Png, 0.1), gradient(8, 6)));
    auto set = writer->finish();
    ASSERT_TRUE(set);

    hm::ImageSetSummary summary = hm::summarize(*set);
    EXPECT_EQ(summary.frames, 4u);
    EXPECT_EQ(summary.per_camera_purpose["bottom"]["pitch-sweep"], 2);
    EXPECT_EQ(summary.per_camera_purpose["top"]["offset"], 1);
    EXPECT_EQ(summary.per_camera_purpose["top"]["validation"], 1);
    EXPECT_EQ(summary.per_camera_purpose.size(), 2u);
    EXPECT_EQ(summary.min_pitch_rad, -0.3);
    EXPECT_EQ(summary.max_pitch_rad, 0.4);
    EXPECT_EQ(summary.min_yaw_rad, -0.4 / 3.0);
    EXPECT_EQ(summary.max_yaw_rad, 0.3 / 3.0);
    EXPECT_EQ(summary.sizes["16x12"], 3);
    EXPECT_EQ(summary.sizes["8x6"], 1);
    EXPECT_EQ(summary.formats["png"], 3);
    EXPECT_EQ(summary.formats["yuyv"], 1);
    EXPECT_FALSE(summary.has_truth);
    EXPECT_TRUE(summary.problems.empty());

    // Truncate one frame: summarize reports it and still looks at the others.
    const fs::path broken = fs::path(m_dir) / "frames" / "0001.png";
    const std::string bytes = readText(broken);
    writeText(broken, bytes.substr(0, bytes.size() / 3));
    writeText(fs::path(m_dir) / "frames" / "0002.yuyv", "short");
    writeText(fs::path(m_dir) / "truth.xml", "<truth/>");

    summary = hm::summarize(*set);
    EXPECT_TRUE(summary.has_truth);
    ASSERT_EQ(summary.problems.size(), 2u);
    expectErrorContains(summary.problems[0], "frames/0001.png");
    expectErrorContains(summary.problems[1], "frames/0002.yuyv");

    const hm::ImageSetSummary quick = hm::summarize(*set, false);
    EXPECT_TRUE(quick.problems.empty()) << "without decoding nothing is loaded";
    EXPECT_EQ(quick.frames, 4u);
}

TEST(ImageSetSummary, EmptySetHasZeroRanges)
{
    ImageSet set;
    set.dir = "/nonexistent-hm-set";
    const hm::ImageSetSummary summary = hm::summarize(set);
    EXPECT_EQ(summary.frames, 0u);
    EXPECT_EQ(summary.min_pitch_rad, 0.0);
    EXPECT_FALSE(summary.has_truth);
}
