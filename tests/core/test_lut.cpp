// Colour classes, the lookup table's on-disk format and the editing commands with undo/redo.
#include "hm/core/colour_classes.h"
#include "hm/core/lut.h"
#include "hm/core/lut_commands.h"
#include "hm/core/yuyv.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

using namespace hm;
namespace fs = std::filesystem;

namespace {

ColourClasses standardClasses()
{
    auto c = ColourClasses::standard();
    EXPECT_TRUE(c.ok()) << (c.ok() ? "" : c.message());
    return *c;
}

ColourLut emptyLut(int bits = 6)
{
    auto lut = ColourLut::create(standardClasses(), bits);
    EXPECT_TRUE(lut.ok());
    return *lut;
}

ClassId id(const ColourLut &lut, const char *name)
{
    return *lut.classes().find(name);
}

// A table with many runs of varied length: random blobs of classes in YUV space.
ColourLut busyLut(int bits, unsigned seed)
{
    ColourLut lut = emptyLut(bits);
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> level(0, 255), cls(1, lut.classes().size() - 1);
    std::uniform_real_distribution<double> radius(0.0, 20.0);
    for (int i = 0; i < 40; ++i) {
        AssignColoursCommand cmd(lut, {Yuv{std::uint8_t(level(rng)), std::uint8_t(level(rng)),
                                            std::uint8_t(level(rng))}},
                                 ClassId(cls(rng)), radius(rng));
        cmd.redo();
    }
    return lut;
}

// A file in this process's scratch folder, which goes when the process ends.
std::string tempPath(const std::string &name)
{
    struct Folder {
        fs::path dir = fs::temp_directory_path() / ("hm_test_lut_" + std::to_string(::getpid()));
        ~Folder()
        {
            std::error_code ec;
            fs::remove_all(dir, ec);
        }
    };
    static Folder folder;
    fs::create_directories(folder.dir);
    return (folder.dir / name).string();
}

std::vector<std::uint8_t> readBytes(const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

} // namespace

TEST(ColourClasses, StandardFileHasTheClassesTheIssueNames)
{
    const ColourClasses c = standardClasses();
    EXPECT_EQ(c.at(kUnknownClass).name, "unknown");
    for (const char *name : {"field", "line", "goal", "ball", "team-red", "team-blue"})
        EXPECT_TRUE(c.find(name).has_value()) << name;
}

TEST(ColourClasses, BadFilesAreRefusedWithFileAndLine)
{
    const std::string path = tempPath("classes.xml");
    auto write = [&](const char *text) {
        std::ofstream(path) << text;
        return ColourClasses::load(path);
    };
    auto dup = write("<hmanager-colour-classes version=\"1\">\n"
                     "<class name=\"unknown\" display=\"#000000\"/>\n"
                     "<class name=\"field\" display=\"#00ff00\"/>\n"
                     "<class name=\"field\" display=\"#00ff00\"/>\n"
                     "</hmanager-colour-classes>\n");
    ASSERT_FALSE(dup.ok());
    EXPECT_NE(dup.message().find("listed twice"), std::string::npos) << dup.message();
    auto colour = write("<hmanager-colour-classes version=\"1\">\n"
                        "<class name=\"unknown\" display=\"#000000\"/>\n"
                        "<class name=\"field\" display=\"green\"/>\n"
                        "</hmanager-colour-classes>\n");
    ASSERT_FALSE(colour.ok());
    EXPECT_NE(colour.message().find(path + ":3:"), std::string::npos) << colour.message();
    auto first = write("<hmanager-colour-classes version=\"1\">\n"
                       "<class name=\"field\" display=\"#00ff00\"/>\n"
                       "</hmanager-colour-classes>\n");
    ASSERT_FALSE(first.ok());
    EXPECT_NE(first.message().find("'unknown'"), std::string::npos) << first.message();
    auto newer = write("<hmanager-colour-classes version=\"2\"/>\n");
    ASSERT_FALSE(newer.ok());
    EXPECT_NE(newer.message().find("version 2"), std::string::npos) << newer.message();
}

// A name is shown in menus and one-line messages: invalid UTF-8, a NUL (which cut the name short)
// or a newline (a two-line error from merge) are refused where the file says so.
TEST(ColourClasses, NamesMustBeUtf8WithoutControlCharacters)
{
    const std::string path = tempPath("names.xml");
    auto load = [&](const std::string &name) {
        std::ofstream(path, std::ios::binary)
            << "<hmanager-colour-classes version=\"1\">\n"
               "<class name=\"unknown\" display=\"#000000\"/>\n"
               "<class name=\"" + name + "\" display=\"#00ff00\"/>\n"
               "</hmanager-colour-classes>\n";
        return ColourClasses::load(path);
    };
    for (const std::string &bad : {std::string("fi\xff" "eld"), std::string("\xc0\xaf"),
                                   std::string("\xed\xa0\x80"), std::string("fi&#10;eld"),
                                   std::string("fi&#9;eld")}) {
        auto classes = load(bad);
        ASSERT_FALSE(classes.ok()) << bad;
        EXPECT_NE(classes.message().find(path + ":3: <class> name '"), std::string::npos)
            << classes.message();
        EXPECT_EQ(classes.message().find('\n'), std::string::npos) << "one line";
    }
    auto nul = load("fi&#0;eld");
    ASSERT_FALSE(nul.ok()) << "the NUL cut the name to 'fi'";
    EXPECT_NE(nul.message().find(path + ":3: character reference &#0;"), std::string::npos)
        << nul.message();
    auto good = load("gr\xc3\xbcn \xe2\x9c\x93"); // "grün ✓"
    EXPECT_TRUE(good.ok()) << good.message();

    std::vector<hm::ColourClass> list(2);
    list[0].name = "unknown";
    list[1].name = "two\nlines";
    auto from_list = ColourClasses::fromList(list);
    ASSERT_FALSE(from_list.ok());
    EXPECT_NE(from_list.message().find("'two\\x0alines' holds control character 10"),
              std::string::npos)
        << from_list.message();
}

TEST(ColourLut, IndexesSixOrSevenBitsPerChannel)
{
    const ColourLut six = emptyLut(6);
    EXPECT_EQ(six.cellCount(), std::size_t(1) << 18);
    EXPECT_EQ(six.cellIndex(255, 255, 255), six.cellCount() - 1);
    EXPECT_EQ(six.cellIndex(4, 0, 0), std::size_t(1) << 12);
    EXPECT_EQ(six.cellIndex(3, 3, 3), 0u); // same cell: 4 levels per cell at 6 bits
    const ColourLut seven = emptyLut(7);
    EXPECT_EQ(seven.cellCount(), std::size_t(1) << 21);
    EXPECT_NE(seven.cellIndex(2, 0, 0), seven.cellIndex(0, 0, 0));
    EXPECT_FALSE(ColourLut::create(standardClasses(), 8).ok());
    // The centre of a cell lies in that cell.
    for (std::size_t i : {std::size_t(0), std::size_t(12345), six.cellCount() - 1})
        EXPECT_EQ(six.cellIndex(six.cellCentre(i)), i);
}

TEST(ColourLutFormat, RoundTripIsBitExactBothWays)
{
    for (int bits : {6, 7}) {
        const ColourLut lut = busyLut(bits, 11u + unsigned(bits));
        const std::vector<std::uint8_t> bytes = lut.encode();
        auto back = ColourLut::decode(bytes.data(), bytes.size());
        ASSERT_TRUE(back.ok()) << back.message();
        EXPECT_TRUE(*back == lut);
        EXPECT_EQ(back->encode(), bytes);
        // Run-length encoding keeps a table of blobs small.
        EXPECT_LT(bytes.size(), lut.cellCount() / 8) << bits << " bits";

        const std::string path = tempPath("t" + std::to_string(bits) + ".hmlut");
        ASSERT_TRUE(lut.save(path).ok());
        EXPECT_EQ(readBytes(path), bytes);
        auto loaded = ColourLut::load(path);
        ASSERT_TRUE(loaded.ok()) << loaded.message();
        EXPECT_TRUE(*loaded == lut);
        EXPECT_FALSE(fs::exists(path + ".tmp"));
    }
}

TEST(ColourLutFormat, EveryTruncationIsAnErrorNeverAPartialTable)
{
    const std::vector<std::uint8_t> bytes = busyLut(6, 3).encode();
    for (std::size_t n = 0; n < bytes.size(); ++n) {
        auto r = ColourLut::decode(bytes.data(), n, "cut.hmlut");
        ASSERT_FALSE(r.ok()) << "accepted a file cut to " << n << " of " << bytes.size() << " bytes";
        EXPECT_EQ(r.message().rfind("cut.hmlut:", 0), 0u) << r.message();
    }
}

TEST(ColourLutFormat, EverySingleBitFlipIsDetected)
{
    const std::vector<std::uint8_t> good = busyLut(6, 5).encode();
    for (std::size_t i = 0; i < good.size(); ++i)
        for (int bit = 0; bit < 8; bit += 3) {
            std::vector<std::uint8_t> bad = good;
            bad[i] ^= std::uint8_t(1 << bit);
            auto r = ColourLut::decode(bad.data(), bad.size(), "flip.hmlut");
            ASSERT_FALSE(r.ok()) << "byte " << i << " bit " << bit;
        }
}

TEST(ColourLutFormat, NewerVersionAndForeignFilesAreRefusedClearly)
{
    std::vector<std::uint8_t> bytes = emptyLut().encode();
    bytes[8] = 2; // version, little-endian u16 after the 8-byte magic
    auto newer = ColourLut::decode(bytes.data(), bytes.size(), "new.hmlut");
    ASSERT_FALSE(newer.ok());
    EXPECT_NE(newer.message().find("version 2 is not supported"), std::string::npos)
        << newer.message();
    const std::string text = "P6\n640 480\n255\n";
    auto foreign = ColourLut::decode(reinterpret_cast<const std::uint8_t *>(text.data()),
                                     text.size(), "image.ppm");
    ASSERT_FALSE(foreign.ok());
    EXPECT_NE(foreign.message().find("bad magic"), std::string::npos);
    auto missing = ColourLut::load(tempPath("does-not-exist.hmlut"));
    ASSERT_FALSE(missing.ok());
    EXPECT_NE(missing.message().find("cannot open"), std::string::npos);
}

TEST(ColourLutFormat, FailedSaveLeavesTheOldFileIntact)
{
    const std::string path = tempPath("keep.hmlut");
    const ColourLut old = busyLut(6, 1);
    ASSERT_TRUE(old.save(path).ok());
    // A directory cannot be renamed over by a file: the rename step fails after the temp write.
    const std::string dir_path = tempPath("a-directory.hmlut");
    fs::create_directories(dir_path + "/inside");
    EXPECT_FALSE(busyLut(6, 2).save(dir_path).ok());
    EXPECT_FALSE(fs::exists(dir_path + ".tmp"));
    auto still = ColourLut::load(path);
    ASSERT_TRUE(still.ok());
    EXPECT_TRUE(*still == old);
}

TEST(LutCommands, ClickAssignsANeighbourhoodAndUndoRestoresIt)
{
    ColourLut lut = emptyLut();
    const ColourLut before = lut;
    const ClassId field = id(lut, "field");
    const Yuv green{90, 100, 95};
    LutUndoStack stack;
    stack.push(std::make_unique<AssignColoursCommand>(lut, std::vector<Yuv>{green}, field, 10.0));
    EXPECT_EQ(lut.classify(green), field);
    EXPECT_EQ(lut.classify(96, 100, 95), field);  // 6 levels away: inside the radius
    EXPECT_EQ(lut.classify(90, 100, 80), kUnknownClass); // 15 levels away: outside
    const auto counts = lut.cellsPerClass();
    // A ball of radius 10 levels holds about 4/3 pi 10^3 / 4^3 = 65 cells of 4^3 levels.
    EXPECT_GT(counts[field], 40u);
    EXPECT_LT(counts[field], 100u);
    const ColourLut after = lut;
    stack.undo();
    EXPECT_TRUE(lut == before);
    stack.redo();
    EXPECT_TRUE(lut == after);
}

namespace {

// The YUV of a surface of colour `bgr` under light `gain` times as bright, as the camera sees it
// (scaled and saturated in BGR, converted as the frames are).
Yuv seenUnderLight(const cv::Vec3b &bgr, double gain)
{
    cv::Mat px(1, 2, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2])), lit;
    px.convertTo(lit, CV_8UC3, gain);
    const cv::Mat yuyv = bgrToYuyv(lit);
    const std::uint8_t *p = yuyv.ptr<std::uint8_t>(0);
    return {p[0], p[1], p[3]};
}

} // namespace

// A yellow post under brighter and dimmer light: its chroma grows with its brightness, so the
// colours lie along a ray in YUV, most of them outside a ball around the clicked one. A click
// with a light range covers the ray and nothing of other hues (white paint, carpet, grey).
TEST(LutCommands, AClickWithALightRangeCoversTheColourUnderBrighterAndDimmerLight)
{
    const cv::Vec3b yellow(40, 190, 200);
    const Yuv clicked = seenUnderLight(yellow, 1.0);
    for (const bool with_light : {false, true}) {
        ColourLut lut = emptyLut();
        const ColourLut before = lut;
        const ClassId goal = id(lut, "goal");
        LutUndoStack stack;
        auto click = std::make_unique<AssignColoursCommand>(lut, std::vector<Yuv>{clicked}, goal, 8.0,
                                                            AssignPolicy::KeepAssigned,
                                                            with_light ? LightRange{0.7, 1.4} : LightRange{});
        const std::string text = click->text();
        EXPECT_EQ(text, with_light ? "assign goal (r=8) (light x0.7-1.4)" : "assign goal (r=8)");
        stack.push(std::move(click));
        EXPECT_EQ(lut.classify(clicked), goal);
        for (const double gain : {0.7, 0.8, 1.2, 1.4}) {
            const Yuv c = seenUnderLight(yellow, gain);
            EXPECT_EQ(lut.classify(c) == goal, with_light)
                << "gain " << gain << ": (" << int(c.y) << ", " << int(c.u) << ", " << int(c.v) << ")";
        }
        for (const double gain : {0.6, 1.0, 1.5})
            for (const cv::Vec3b &other : {cv::Vec3b(235, 235, 235), cv::Vec3b(40, 140, 40), cv::Vec3b(120, 120, 120)})
                EXPECT_EQ(lut.classify(seenUnderLight(other, gain)), kUnknownClass) << gain;
        stack.undo();
        EXPECT_TRUE(lut == before);
    }
}

TEST(LutCommands, KeepAssignedRefinesWithoutStealing)
{
    ColourLut lut = emptyLut();
    const ClassId field = id(lut, "field"), line = id(lut, "line");
    AssignColoursCommand a(lut, {Yuv{100, 100, 100}}, field, 12.0);
    a.redo();
    // Cell (108..111, 100..103, 100..103) is within 12 levels of both clicks.
    AssignColoursCommand b(lut, {Yuv{112, 104, 104}}, line, 12.0, AssignPolicy::KeepAssigned);
    b.redo();
    EXPECT_EQ(lut.classify(108, 100, 100), field);
    EXPECT_EQ(lut.classify(122, 104, 104), line);
    AssignColoursCommand c(lut, {Yuv{112, 104, 104}}, line, 12.0, AssignPolicy::Overwrite);
    c.redo();
    EXPECT_EQ(lut.classify(108, 100, 100), line);
    EXPECT_EQ(lut.classify(92, 100, 100), field);
}

TEST(LutCommands, EraseClearAndRegionWithUndo)
{
    ColourLut lut = emptyLut();
    const ClassId field = id(lut, "field"), ball = id(lut, "ball");
    LutUndoStack stack;
    // Assign from a region: a 4x2 YUYV patch of two colours, the mask keeps the left half.
    cv::Mat yuyv(2, 4, CV_8UC2);
    for (int v = 0; v < 2; ++v) {
        std::uint8_t *p = yuyv.ptr<std::uint8_t>(v);
        const std::uint8_t left[4] = {80, 100, 90, 100}, right[4] = {200, 60, 210, 200};
        std::copy(left, left + 4, p);
        std::copy(right, right + 4, p + 4);
    }
    cv::Mat mask(2, 4, CV_8UC1, cv::Scalar(0));
    mask.colRange(0, 2).setTo(255);
    auto samples = yuvSamples(yuyv, mask);
    ASSERT_TRUE(samples.ok());
    EXPECT_EQ(samples->size(), 2u); // Y 80 and Y 90 with the pair's chroma
    stack.push(std::make_unique<AssignColoursCommand>(lut, *samples, field));
    EXPECT_EQ(lut.classify(80, 100, 100), field);
    EXPECT_EQ(lut.classify(90, 100, 100), field);
    EXPECT_EQ(lut.classify(200, 60, 200), kUnknownClass);
    stack.push(std::make_unique<AssignColoursCommand>(lut, std::vector<Yuv>{{200, 60, 200}}, ball, 8));
    const ColourLut both = lut;

    stack.push(std::make_unique<EraseColoursCommand>(lut, std::vector<Yuv>{{200, 60, 200}}, 0.0));
    EXPECT_EQ(lut.classify(200, 60, 200), kUnknownClass);
    EXPECT_EQ(lut.classify(204, 60, 200), ball); // neighbour kept: erase radius 0
    stack.push(std::make_unique<ClearClassCommand>(lut, ball));
    EXPECT_EQ(lut.cellsPerClass()[ball], 0u);
    EXPECT_EQ(lut.classify(80, 100, 100), field);
    stack.undo();
    stack.undo();
    EXPECT_TRUE(lut == both);
    EXPECT_EQ(stack.index(), 2u);
    // A new command drops the redo tail.
    stack.push(std::make_unique<ClearClassCommand>(lut, field));
    EXPECT_FALSE(stack.canRedo());
    EXPECT_EQ(stack.count(), 3u);
}

TEST(LutCommands, MergeMatchesClassesByNameAcrossResolutions)
{
    ColourLut ours = emptyLut(6);
    ColourLut theirs = emptyLut(7);
    const ClassId field = id(ours, "field"), goal = id(ours, "goal");
    AssignColoursCommand(ours, {Yuv{100, 100, 100}}, field, 8).redo();
    AssignColoursCommand(theirs, {Yuv{100, 100, 100}}, goal, 8).redo();
    AssignColoursCommand(theirs, {Yuv{180, 40, 160}}, goal, 8).redo();
    const ColourLut before = ours;

    auto fill = MergeTablesCommand::create(ours, theirs, MergePolicy::FillUnknown);
    ASSERT_TRUE(fill.ok()) << fill.message();
    (*fill)->redo();
    EXPECT_EQ(ours.classify(100, 100, 100), field); // ours kept
    EXPECT_EQ(ours.classify(180, 40, 160), goal);   // theirs filled in
    (*fill)->undo();
    EXPECT_TRUE(ours == before);
    auto wins = MergeTablesCommand::create(ours, theirs, MergePolicy::OtherWins);
    ASSERT_TRUE(wins.ok());
    (*wins)->redo();
    EXPECT_EQ(ours.classify(100, 100, 100), goal);

    // A table with a class we do not know cannot be merged silently.
    std::vector<ColourClass> list = theirs.classes().classes();
    list.push_back({"mystery", 1, 2, 3});
    auto odd_classes = ColourClasses::fromList(list);
    ASSERT_TRUE(odd_classes.ok());
    auto odd = ColourLut::create(*odd_classes, 6);
    ASSERT_TRUE(odd.ok());
    auto refused = MergeTablesCommand::create(ours, *odd, MergePolicy::FillUnknown);
    ASSERT_FALSE(refused.ok());
    EXPECT_NE(refused.message().find("mystery"), std::string::npos);
}
