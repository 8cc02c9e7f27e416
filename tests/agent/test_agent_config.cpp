// The configuration folder: the agent's own SHA-256 against core's, loading, reloading on change,
// keeping the old configuration when a push is broken, and installing the colour table.
#include "hm/agent/config_folder.h"
#include "hm/agent/sha256.h"
#include "hm/core/robot_config.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <random>
#include <thread>

#include <sys/stat.h>
#include <unistd.h>

using namespace hm::agent;

namespace {

struct TempDir {
    std::string path;
    TempDir()
    {
        char name[] = "/tmp/hm-agent-config-XXXXXX";
        path = ::mkdtemp(name);
    }
    ~TempDir() { [[maybe_unused]] int rc = std::system(("rm -rf '" + path + "'").c_str()); }
};

std::string readAll(const std::string &path)
{
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

/// As `push` does: written beside and renamed over the old file.
void writeAtomically(const std::string &path, const std::string &bytes)
{
    const std::string tmp = path + ".part";
    std::ofstream(tmp, std::ios::binary) << bytes;
    ASSERT_EQ(std::rename(tmp.c_str(), path.c_str()), 0);
}

std::string config(const std::string &robot, const std::string &lutSha = {})
{
    std::string xml = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- test -->\n<hmanager-config version=\"4\" robot=\"" +
                      robot + "\">\n";
    if (!lutSha.empty())
        xml += "    <lut path=\"colour/lut.bin\" sha256=\"" + lutSha + "\"/>\n";
    return xml + "</hmanager-config>\n";
}

} // namespace

TEST(AgentSha256, KnownVectorsAndCoresDigestOnEveryBlockEdge)
{
    EXPECT_EQ(sha256Hex(std::string()), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(sha256Hex(std::string("abc")), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    EXPECT_EQ(sha256Hex(std::string(1000000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
    std::mt19937 rng(7);
    for (std::size_t n = 0; n < 300; ++n) {
        std::string bytes(n, '\0');
        for (auto &b : bytes)
            b = char(rng());
        ASSERT_EQ(sha256Hex(bytes), hm::sha256Hex(bytes)) << n << " bytes";
    }
    // Fed in pieces, the same digest.
    std::string bytes(5000, 'x');
    Sha256 sha;
    for (std::size_t at = 0; at < bytes.size(); at += 77)
        sha.update(bytes.data() + at, std::min<std::size_t>(77, bytes.size() - at));
    const auto digest = sha.finish();
    char hex[65] = {};
    for (int i = 0; i < 32; ++i)
        std::snprintf(hex + 2 * i, 3, "%02x", digest[std::size_t(i)]);
    EXPECT_EQ(std::string(hex), hm::sha256Hex(bytes));
}

TEST(AgentConfig, LoadsReloadsOnChangeAndKeepsTheOldConfigurationWhenAPushIsBroken)
{
    TempDir dir;
    ConfigFolder folder({dir.path, "config.xml", {}});
    EXPECT_TRUE(folder.check());
    EXPECT_FALSE(folder.status().loaded);
    EXPECT_NE(folder.status().error.find("does not exist"), std::string::npos);
    EXPECT_FALSE(folder.check()) << "nothing changed";

    const std::string first = config("nao-5");
    writeAtomically(dir.path + "/config.xml", first);
    EXPECT_TRUE(folder.check());
    EXPECT_TRUE(folder.status().loaded);
    EXPECT_EQ(folder.status().digest, hm::sha256Hex(first));
    EXPECT_EQ(folder.status().robot_id, "nao-5");
    EXPECT_EQ(folder.status().generation, 1u);
    EXPECT_EQ(folder.status().error, "");

    // The same bytes again (a second push of the same file): no reload.
    writeAtomically(dir.path + "/config.xml", first);
    EXPECT_FALSE(folder.check());
    EXPECT_EQ(folder.status().generation, 1u);

    const std::string second = config("nao-6");
    writeAtomically(dir.path + "/config.xml", second);
    EXPECT_TRUE(folder.check());
    EXPECT_EQ(folder.status().generation, 2u);
    EXPECT_EQ(folder.status().digest, hm::sha256Hex(second));

    writeAtomically(dir.path + "/config.xml", "not xml at all");
    EXPECT_TRUE(folder.check());
    EXPECT_TRUE(folder.status().loaded);
    EXPECT_EQ(folder.status().digest, hm::sha256Hex(second)) << "the previous configuration stays in use";
    EXPECT_EQ(folder.status().generation, 2u);
    EXPECT_NE(folder.status().error.find("not an XML file"), std::string::npos);

    writeAtomically(dir.path + "/config.xml", "<other-root/>");
    EXPECT_TRUE(folder.check());
    EXPECT_NE(folder.status().error.find("<hmanager-config>"), std::string::npos);

    // Rewritten in place (same inode) with other bytes of the same size: still noticed.
    std::ofstream(dir.path + "/config.xml", std::ios::binary) << config("nao-7");
    EXPECT_TRUE(folder.check());
    EXPECT_EQ(folder.status().generation, 3u);
    EXPECT_EQ(folder.status().robot_id, "nao-7");
}

TEST(AgentConfig, TheColourTableIsInstalledOnceItMatchesItsDigest)
{
    TempDir dir;
    const std::string lutOut = dir.path + "/vision/lut.bin";
    ConfigFolder folder({dir.path, "config.xml", lutOut});
    EXPECT_EQ(folder.lutPath(), lutOut);
    EXPECT_EQ(ConfigFolder({dir.path, "config.xml", {}}).lutPath(), dir.path + "/active/lut.bin");
    std::string lut(4096, '\0');
    for (std::size_t i = 0; i < lut.size(); ++i)
        lut[i] = char(i * 7);
    // The configuration arrives before its table: not loaded yet, and looked at again.
    writeAtomically(dir.path + "/config.xml", config("nao-5", hm::sha256Hex(lut)));
    EXPECT_TRUE(folder.check());
    EXPECT_FALSE(folder.status().loaded);
    EXPECT_NE(folder.status().error.find("colour table"), std::string::npos);
    ::mkdir((dir.path + "/colour").c_str(), 0755);
    writeAtomically(dir.path + "/colour/lut.bin", lut.substr(0, 100)); // wrong bytes
    folder.check();
    EXPECT_FALSE(folder.status().loaded);
    EXPECT_NE(folder.status().error.find("sha256"), std::string::npos);
    writeAtomically(dir.path + "/colour/lut.bin", lut);
    EXPECT_TRUE(folder.check());
    EXPECT_TRUE(folder.status().loaded) << folder.status().error;
    EXPECT_EQ(folder.status().generation, 1u);
    EXPECT_EQ(readAll(lutOut), lut);

    // A reference outside the folder is refused.
    writeAtomically(dir.path + "/config.xml",
                    "<hmanager-config version=\"4\" robot=\"x\"><lut path=\"../etc/passwd\" sha256=\"00\"/></hmanager-config>");
    EXPECT_TRUE(folder.check());
    EXPECT_NE(folder.status().error.find("not a relative path"), std::string::npos);
    EXPECT_EQ(folder.status().generation, 1u);
}
