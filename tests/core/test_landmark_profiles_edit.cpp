// Landmark profiles as an editor changes them: toXml() round trips through the reader and is valid
// against the schema, fromParts() refuses what the reader refuses, in the reader's words.
#include "hm/core/field_model.h"
#include "hm/core/landmark_profiles.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <unistd.h>

using namespace hm;
namespace fs = std::filesystem;

namespace {

const char *const kProfileFiles[] = {"landmark-profiles.xml", "landmark-profiles-white-goals.xml"};

bool haveXmllint()
{
    return std::system("command -v xmllint >/dev/null 2>&1") == 0;
}

fs::path testDir()
{
    const fs::path dir =
        fs::temp_directory_path() / ("hm_test_profiles_edit_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    return dir;
}

/// Everything but the line numbers (which name where each was read) must survive a round trip.
void expectSameProfiles(const LandmarkProfiles &a, const LandmarkProfiles &b)
{
    EXPECT_EQ(a.fieldClass(), b.fieldClass());
    EXPECT_EQ(a.groundClasses(), b.groundClasses());
    ASSERT_EQ(a.profiles().size(), b.profiles().size());
    for (std::size_t i = 0; i < a.profiles().size(); ++i) {
        const LandmarkProfile &p = a.profiles()[i];
        const LandmarkProfile &q = b.profiles()[i];
        SCOPED_TRACE(p.name);
        EXPECT_EQ(p.name, q.name);
        EXPECT_EQ(p.kind, q.kind);
        EXPECT_EQ(p.classes, q.classes);
        EXPECT_EQ(p.size_mm, q.size_mm);
        EXPECT_EQ(p.height_mm, q.height_mm);
        ASSERT_EQ(p.limits.size(), q.limits.size());
        for (std::size_t j = 0; j < p.limits.size(); ++j) {
            EXPECT_EQ(p.limits[j].quantity, q.limits[j].quantity);
            EXPECT_EQ(p.limits[j].min, q.limits[j].min) << p.limits[j].quantity;
            EXPECT_EQ(p.limits[j].max, q.limits[j].max) << p.limits[j].quantity;
        }
    }
}

/// The message without its "SOURCE:LINE: " prefix.
std::string withoutLocation(const std::string &message, const std::string &source)
{
    const std::string prefix = source + ":";
    if (message.compare(0, prefix.size(), prefix) != 0)
        return "(no location) " + message;
    std::size_t i = prefix.size();
    while (i < message.size() && std::isdigit(static_cast<unsigned char>(message[i])))
        ++i;
    return message.compare(i, 2, ": ") == 0 ? message.substr(i + 2) : "(no line) " + message;
}

int locationLine(const std::string &message, const std::string &source)
{
    return std::atoi(message.c_str() + source.size() + 1);
}

std::string lineOfText(const std::string &text, int line)
{
    std::istringstream in(text);
    std::string out;
    for (int i = 0; i < line && std::getline(in, out); ++i) {
    }
    return out;
}

std::string readerError(const std::string &body)
{
    const std::string xml = "<hmanager-landmark-profiles version=\"1\" field_class=\"field\">\n" +
                            body + "</hmanager-landmark-profiles>\n";
    auto p = LandmarkProfiles::parse(xml, "p.xml");
    return p ? std::string("(parsed)") : withoutLocation(p.message(), "p.xml");
}

LandmarkProfile post()
{
    LandmarkProfile p;
    p.name = "post";
    p.kind = LandmarkKind::GoalPost;
    p.classes = {"goal"};
    p.size_mm = 100;
    LandmarkLimit aspect;
    aspect.quantity = "aspect";
    aspect.min = 1.5;
    p.limits.push_back(aspect);
    return p;
}

const std::string kPostXml =
    "<landmark name=\"post\" kind=\"goal-post\" classes=\"goal\" size_mm=\"100\">\n";

/// fromParts()'s message for the profiles, without its location.
std::string editError(const std::vector<LandmarkProfile> &profiles)
{
    auto p = LandmarkProfiles::fromParts("field", {}, profiles, "edit");
    return p ? std::string("(accepted)") : withoutLocation(p.message(), "edit");
}

} // namespace

TEST(LandmarkProfilesEdit, ShippedFilesRoundTripThroughToXml)
{
    for (const char *name : kProfileFiles) {
        SCOPED_TRACE(name);
        auto original = LandmarkProfiles::load(resourceDir() + "/" + name);
        ASSERT_TRUE(original) << original.message();
        const std::string xml = original->toXml();
        EXPECT_EQ(xml, original->toXml()) << "not deterministic";
        auto back = LandmarkProfiles::parse(xml, "generated");
        ASSERT_TRUE(back) << back.message() << "\n" << xml;
        expectSameProfiles(*original, *back);
        EXPECT_EQ(back->toXml(), xml);
        EXPECT_EQ(back->source(), "generated");
    }
}

TEST(LandmarkProfilesEdit, NumbersRoundTripExactly)
{
    LandmarkProfile p = post();
    p.size_mm = 0.1 + 0.2; // 0.30000000000000004: 17 significant digits
    p.height_mm = 1e-300;
    p.limits[0].min = -1234.5678901234567;
    p.limits[0].max = 1.0 / 3.0;
    LandmarkLimit area;
    area.quantity = "area_px";
    area.max = 1e17;
    p.limits.push_back(area);
    auto made = LandmarkProfiles::fromParts("field", {"field", "line"}, {p}, "edit");
    ASSERT_TRUE(made) << made.message();
    const LandmarkProfile &q = made->profiles().front();
    EXPECT_EQ(q.size_mm, 0.1 + 0.2);
    EXPECT_EQ(q.height_mm, 1e-300);
    EXPECT_EQ(q.limits[0].min, -1234.5678901234567);
    EXPECT_EQ(q.limits[0].max, 1.0 / 3.0);
    EXPECT_FALSE(q.limits[1].min.has_value());
    EXPECT_EQ(q.limits[1].max, 1e17);
    auto back = LandmarkProfiles::parse(made->toXml(), "again");
    ASSERT_TRUE(back) << back.message();
    expectSameProfiles(*made, *back);
}

TEST(LandmarkProfilesEdit, FromPartsOfAFileIsTheFile)
{
    auto standard = LandmarkProfiles::standard();
    ASSERT_TRUE(standard) << standard.message();
    auto made = LandmarkProfiles::fromParts(standard->fieldClass(), standard->groundClasses(),
                                            standard->profiles(), "edit");
    ASSERT_TRUE(made) << made.message();
    expectSameProfiles(*standard, *made);
    EXPECT_EQ(made->toXml(), standard->toXml());
    EXPECT_EQ(made->source(), "edit");

    // No ground classes: the field class alone, as in a file without the attribute.
    auto plain = LandmarkProfiles::fromParts("carpet", {}, {post()}, "edit");
    ASSERT_TRUE(plain) << plain.message();
    EXPECT_EQ(plain->groundClasses(), std::vector<std::string>{"carpet"});
}

TEST(LandmarkProfilesEdit, FromPartsRefusesWhatTheReaderRefusesInItsWords)
{
    const std::string end = "</landmark>\n";
    {
        LandmarkProfile p = post();
        p.limits[0].min = 3;
        p.limits[0].max = 2;
        const std::string reader =
            readerError(kPostXml + "<limit quantity=\"aspect\" min=\"3\" max=\"2\"/>\n" + end);
        EXPECT_EQ(reader, "<limit> min 3 is above max 2");
        EXPECT_EQ(editError({p}), reader + " [landmark 'post', limit 'aspect']");
    }
    {
        LandmarkProfile p = post();
        p.limits[0].quantity = "arm_mm";
        const std::string reader =
            readerError(kPostXml + "<limit quantity=\"arm_mm\" min=\"1.5\"/>\n" + end);
        EXPECT_NE(reader.find("quantity 'arm_mm' is not measured on a goal-post (known: area_px"),
                  std::string::npos)
            << reader;
        EXPECT_EQ(editError({p}), reader + " [landmark 'post', limit 'arm_mm']");
    }
    {
        const std::string reader = readerError(kPostXml + "<limit quantity=\"aspect\" min=\"1.5\"/>\n" +
                                               end + kPostXml + end);
        EXPECT_EQ(reader, "<landmark name='post'> is defined twice");
        LandmarkProfile twin = post();
        twin.limits.clear();
        EXPECT_EQ(editError({post(), twin}), reader);
    }
    {
        LandmarkProfile p = post();
        p.size_mm = 0;
        p.limits[0].quantity = "size_ratio";
        const std::string reader = readerError(
            "<landmark name=\"post\" kind=\"goal-post\" classes=\"goal\">\n"
            "<limit quantity=\"size_ratio\" min=\"1.5\"/>\n" + end);
        EXPECT_EQ(reader, "<limit> bounds size_ratio but <landmark name='post'> has no size_mm");
        EXPECT_EQ(editError({p}), reader + " [landmark 'post', limit 'size_ratio']");
    }
    {
        LandmarkProfile p = post();
        p.limits.push_back(p.limits[0]);
        const std::string reader = readerError(kPostXml + "<limit quantity=\"aspect\" min=\"1.5\"/>\n" +
                                               "<limit quantity=\"aspect\" min=\"1.5\"/>\n" + end);
        EXPECT_EQ(editError({p}), reader + " [landmark 'post', limit 'aspect']");
    }
    {
        LandmarkProfile p = post();
        p.limits[0].min.reset();
        const std::string reader = readerError(kPostXml + "<limit quantity=\"aspect\"/>\n" + end);
        EXPECT_EQ(reader, "<limit> needs min, max or both");
        EXPECT_EQ(editError({p}), reader + " [landmark 'post', limit 'aspect']");
    }
    {
        LandmarkProfile p = post();
        p.size_mm = -5;
        const std::string reader = readerError(
            "<landmark name=\"post\" kind=\"goal-post\" classes=\"goal\" size_mm=\"-5\">\n" + end);
        EXPECT_EQ(reader, "<landmark name='post'> size_mm must not be negative");
        EXPECT_EQ(editError({p}), reader);
    }
    {
        LandmarkProfile p = post();
        p.classes.clear();
        EXPECT_EQ(editError({p}), "<landmark name='post'> has an empty attribute 'classes'");
        p = post();
        p.name.clear();
        EXPECT_EQ(editError({p}), "<landmark name=''> has an empty attribute 'name'");
        p = post();
        p.limits[0].max = std::numeric_limits<double>::infinity();
        EXPECT_EQ(editError({p}),
                  "<limit> attribute 'max' is not a finite number: 'inf' [landmark 'post', limit 'aspect']");
    }
    auto none = LandmarkProfiles::fromParts("field", {}, {}, "edit");
    ASSERT_FALSE(none);
    EXPECT_EQ(withoutLocation(none.message(), "edit"), "<hmanager-landmark-profiles> defines no landmark");
    auto no_field = LandmarkProfiles::fromParts("", {}, {post()}, "edit");
    ASSERT_FALSE(no_field);
    EXPECT_EQ(withoutLocation(no_field.message(), "edit"),
              "<hmanager-landmark-profiles> has an empty attribute 'field_class'");
}

TEST(LandmarkProfilesEdit, MessagesNameTheLineOfTheGeneratedDocument)
{
    LandmarkProfile ball;
    ball.name = "ball";
    ball.kind = LandmarkKind::Ball;
    ball.classes = {"line", "black"};
    LandmarkProfile p = post();
    LandmarkLimit lean;
    lean.quantity = "lean_deg";
    lean.min = 30;
    lean.max = 20;
    p.limits.push_back(lean);
    auto made = LandmarkProfiles::fromParts("field", {}, {ball, p}, "edit");
    ASSERT_FALSE(made);
    // The same values with the bad bound dropped give the document the line is counted in.
    p.limits.back().min.reset();
    auto valid = LandmarkProfiles::fromParts("field", {}, {ball, p}, "edit");
    ASSERT_TRUE(valid) << valid.message();
    const std::string line = lineOfText(valid->toXml(), locationLine(made.message(), "edit"));
    EXPECT_NE(line.find("quantity=\"lean_deg\""), std::string::npos) << made.message() << "\n" << line;
    EXPECT_EQ(valid->profiles()[1].limits[1].line, locationLine(made.message(), "edit"));
}

TEST(LandmarkProfilesEdit, ToXmlValidatesAgainstTheSchema)
{
    if (!haveXmllint())
        GTEST_SKIP() << "xmllint is not installed (apt-get install libxml2-utils)";
    const fs::path dir = testDir();
    std::vector<std::pair<std::string, std::string>> documents;
    for (const char *name : kProfileFiles) {
        auto p = LandmarkProfiles::load(resourceDir() + "/" + name);
        ASSERT_TRUE(p) << p.message();
        documents.emplace_back(name, p->toXml());
    }
    LandmarkProfile p = post();
    p.size_mm = 0.1 + 0.2;
    p.limits[0].max = 1e17;
    auto edited = LandmarkProfiles::fromParts("field", {}, {p}, "edit");
    ASSERT_TRUE(edited) << edited.message();
    documents.emplace_back("edited.xml", edited->toXml());

    for (const auto &[name, xml] : documents) {
        const fs::path file = dir / ("generated-" + name);
        std::ofstream(file, std::ios::binary) << xml;
        const fs::path log = dir / "xmllint.log";
        const std::string cmd = "xmllint --noout --schema '" + resourceDir() +
                                "/landmark-profiles.xsd' '" + file.string() + "' > '" +
                                log.string() + "' 2>&1";
        const int rc = std::system(cmd.c_str());
        std::ifstream in(log);
        std::stringstream text;
        text << in.rdbuf();
        EXPECT_EQ(rc, 0) << name << ":\n" << text.str() << "\n" << xml;
    }
    fs::remove_all(dir);
}
