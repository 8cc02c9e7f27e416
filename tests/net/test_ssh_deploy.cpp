// Deployment against a real OpenSSH sshd on 127.0.0.1 (tests/net/sshd_fixture.sh, started by the
// CTest fixture `sshd`; HM_TEST_SSHD_DIR names its folder).
#include "net_test_util.h"

#include "hm/core/robot_config.h"
#include "hm/net/ssh_deploy.h"

#include <QDir>
#include <QFile>
#include <QProcess>
#include <QTemporaryDir>

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

using namespace hm::net;

namespace {

QString fixtureDir()
{
    const char *d = std::getenv("HM_TEST_SSHD_DIR");
    return d ? QString::fromLocal8Bit(d) : QString();
}

QByteArray readAll(const QString &path)
{
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

class Deploy : public ::testing::Test
{
protected:
    void SetUp() override
    {
        m_dir = fixtureDir();
        if (m_dir.isEmpty())
            GTEST_SKIP() << "HM_TEST_SSHD_DIR not set: run through ctest (fixture sshd)";
        ASSERT_TRUE(QFile::exists(m_dir + "/port")) << "the sshd fixture did not start";
        ASSERT_TRUE(m_tmp.isValid());
        // Each test gets its own folder on the "robot" and its own copy of known_hosts.
        m_remote.dir = m_dir + "/robot/" + QString::fromStdString(
                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
        QFile::remove(m_tmp.filePath("known_hosts"));
        ASSERT_TRUE(QFile::copy(m_dir + "/known_hosts", m_tmp.filePath("known_hosts")));
    }
    SshTarget target(const QString &knownHosts = {}) const
    {
        SshTarget t;
        t.host = "127.0.0.1";
        t.port = readAll(m_dir + "/port").trimmed().toInt();
        t.user = QString::fromUtf8(readAll(m_dir + "/user").trimmed());
        t.identity_file = m_dir + "/client_key";
        t.known_hosts_file = knownHosts.isEmpty() ? m_tmp.filePath("known_hosts") : knownHosts;
        return t;
    }
    QString fingerprint() const { return QString::fromLatin1(readAll(m_dir + "/host_key.fingerprint").trimmed()); }
    static QByteArray config(int n, int size = 2000)
    {
        QByteArray b = "<hmanager-config version=\"1\"><!-- " + QByteArray::number(n) + " -->";
        std::mt19937 rng{static_cast<unsigned>(n)};
        while (b.size() < size)
            b += char('a' + rng() % 26);
        return b + "</hmanager-config>\n";
    }

    QString m_dir;
    QTemporaryDir m_tmp;
    RemoteConfigPath m_remote;
};

} // namespace

TEST_F(Deploy, PushThenPullIsByteIdenticalAndTheOldFileBecomesABackup)
{
    SshSession s(target());
    auto c = s.connect();
    ASSERT_TRUE(c.ok()) << c.message();
    EXPECT_EQ(s.hostKey().verdict, HostKeyCheck::Verdict::Known);

    const QByteArray first = config(1), second = config(2, 300000);
    auto p1 = s.push(first, m_remote);
    ASSERT_TRUE(p1.ok()) << p1.message();
    EXPECT_TRUE(p1->backup.isEmpty()); // nothing was there before
    auto pulled = s.pull(m_remote);
    ASSERT_TRUE(pulled.ok()) << pulled.message();
    EXPECT_EQ(*pulled, first);
    EXPECT_EQ(readAll(m_remote.file()), first); // and on the robot's disk

    auto p2 = s.push(second, m_remote, {});
    ASSERT_TRUE(p2.ok()) << p2.message();
    ASSERT_FALSE(p2->backup.isEmpty());
    EXPECT_EQ(s.pull(m_remote).value(), second);
    auto backups = s.listBackups(m_remote);
    ASSERT_TRUE(backups.ok()) << backups.message();
    ASSERT_EQ(backups->size(), 1);
    EXPECT_EQ(backups->first(), p2->backup);
    EXPECT_EQ(readAll(m_remote.dir + "/" + p2->backup), first);
    // No temporaries are left behind.
    EXPECT_TRUE(QDir(m_remote.dir).entryList({".*upload*"}, QDir::Hidden | QDir::Files).isEmpty());
}

TEST_F(Deploy, RollbackRestoresTheNewestBackupAndKeepsTheReplacedFile)
{
    SshSession s(target());
    ASSERT_TRUE(s.connect().ok());
    ASSERT_TRUE(s.push(config(1), m_remote).ok());
    ASSERT_TRUE(s.push(config(2), m_remote).ok());
    ASSERT_TRUE(s.push(config(3), m_remote).ok());
    auto backups = s.listBackups(m_remote);
    ASSERT_TRUE(backups.ok());
    ASSERT_EQ(backups->size(), 2);
    EXPECT_EQ(readAll(m_remote.dir + "/" + backups->at(0)), config(1)); // oldest first

    auto r = s.rollback(m_remote);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_EQ(*r, backups->at(1));
    EXPECT_EQ(s.pull(m_remote).value(), config(2));
    // Rolling back again restores the same backup: it does not toggle.
    ASSERT_TRUE(s.rollback(m_remote).ok());
    EXPECT_EQ(s.pull(m_remote).value(), config(2));
    ASSERT_TRUE(s.rollback(m_remote, backups->at(0)).ok());
    EXPECT_EQ(s.pull(m_remote).value(), config(1));
    EXPECT_FALSE(s.rollback(m_remote, "config.xml.bak-nonsense").ok());
    EXPECT_EQ(QDir(m_remote.dir).entryList({"config.xml.replaced-*"}, QDir::Files).size(), 3);
}

TEST_F(Deploy, PushCutOffMidUploadLeavesThePreviousFileIntact)
{
    const QByteArray previous = config(10), big = config(11, 3 * 1024 * 1024);
    {
        SshSession s(target());
        ASSERT_TRUE(s.connect().ok());
        ASSERT_TRUE(s.push(previous, m_remote).ok());
    }
    {
        SshSession s(target());
        ASSERT_TRUE(s.connect().ok());
        PushOptions options;
        bool cut = false;
        options.progress = [&](qint64 sent, qint64 total) {
            if (!cut && sent > total / 2) {
                s.cutConnectionForTest(); // the network goes away mid-upload
                cut = true;
            }
            return true;
        };
        auto p = s.push(big, m_remote, options);
        ASSERT_TRUE(cut);
        ASSERT_FALSE(p.ok());
        EXPECT_NE(p.message().find("unchanged"), std::string::npos) << p.message();
    }
    EXPECT_EQ(readAll(m_remote.file()), previous);
    SshSession s(target());
    ASSERT_TRUE(s.connect().ok());
    EXPECT_EQ(s.pull(m_remote).value(), previous);
    EXPECT_TRUE(s.listBackups(m_remote).value().isEmpty()); // the cut push made no backup
    // The next push works and clears the cut-off temporary.
    ASSERT_TRUE(s.push(config(12), m_remote).ok());
    EXPECT_EQ(s.pull(m_remote).value(), config(12));
    EXPECT_TRUE(QDir(m_remote.dir).entryList({".*upload*"}, QDir::Hidden | QDir::Files).isEmpty());
}

TEST_F(Deploy, UnknownHostKeyIsReturnedWithItsFingerprintAndAddedOnlyWhenAccepted)
{
    const QString empty = m_tmp.filePath("empty_known_hosts");
    QFile::remove(empty);
    {
        SshSession s(target(empty));
        auto c = s.connect();
        ASSERT_FALSE(c.ok());
        EXPECT_EQ(s.hostKey().verdict, HostKeyCheck::Verdict::Unknown);
        EXPECT_EQ(s.hostKey().fingerprint, fingerprint());
        EXPECT_NE(c.message().find(fingerprint().toStdString()), std::string::npos) << c.message();
        EXPECT_FALSE(QFile::exists(empty) && !readAll(empty).isEmpty());
    }
    {
        SshTarget t = target(empty);
        t.accept_new_host_key = true;
        SshSession s(t);
        auto c = s.connect();
        ASSERT_TRUE(c.ok()) << c.message();
        EXPECT_EQ(s.hostKey().verdict, HostKeyCheck::Verdict::AcceptedNew);
    }
    SshSession again(target(empty));
    ASSERT_TRUE(again.connect().ok());
    EXPECT_EQ(again.hostKey().verdict, HostKeyCheck::Verdict::Known);
}

TEST_F(Deploy, ChangedHostKeyIsRefusedEvenWhenNewKeysWouldBeAccepted)
{
    const QString wrong = m_tmp.filePath("wrong_known_hosts");
    QFile::remove(wrong);
    ASSERT_TRUE(QFile::copy(m_dir + "/wrong_known_hosts", wrong));
    SshTarget t = target(wrong);
    t.accept_new_host_key = true;
    SshSession s(t);
    auto c = s.connect();
    ASSERT_FALSE(c.ok());
    EXPECT_EQ(s.hostKey().verdict, HostKeyCheck::Verdict::Changed);
    EXPECT_NE(c.message().find("REFUSED"), std::string::npos) << c.message();
    EXPECT_EQ(readAll(wrong), readAll(m_dir + "/wrong_known_hosts")); // not "fixed" behind our back
    EXPECT_FALSE(s.push(config(1), m_remote).ok());
}

TEST_F(Deploy, KeyNotAuthorisedIsRefused)
{
    SshTarget t = target();
    t.identity_file = m_dir + "/stranger_key";
    SshSession s(t);
    auto c = s.connect();
    ASSERT_FALSE(c.ok());
    EXPECT_NE(c.message().find("refused the key"), std::string::npos) << c.message();
}

TEST_F(Deploy, ReloadCommandRunsAfterThePushAndItsFailureIsReported)
{
    SshSession s(target());
    ASSERT_TRUE(s.connect().ok());
    PushOptions options;
    options.reload_command = "cat " + shellQuote(m_remote.file()) + " | wc -c";
    auto p = s.push(config(5), m_remote, options);
    ASSERT_TRUE(p.ok()) << p.message();
    EXPECT_EQ(p->reload_output.trimmed().toInt(), config(5).size());
    options.reload_command = "echo cannot reload >&2; exit 7";
    auto failed = s.push(config(6), m_remote, options);
    ASSERT_FALSE(failed.ok());
    EXPECT_NE(failed.message().find("status 7"), std::string::npos) << failed.message();
    EXPECT_EQ(s.pull(m_remote).value(), config(6)); // the file itself was pushed
}

TEST(DeployPaths, NamesThatEscapeTheFolderAreRefused)
{
    for (const char *name : {"", "../x.xml", ".hidden", "a/b.xml", "config.xml.bak-1"}) {
        RemoteConfigPath p;
        p.name = name;
        EXPECT_FALSE(p.validate().ok()) << name;
    }
    EXPECT_TRUE(RemoteConfigPath{}.validate().ok());
    EXPECT_EQ(shellQuote("it's"), QStringLiteral("'it'\\''s'"));
}

// --- the command line ---------------------------------------------------------------------------

namespace {

struct CliRun {
    int code = -1;
    QString out, err;
};

CliRun cli(const QStringList &args)
{
    hmtest::app();
    QProcess p;
    p.start(HM_CLI, args);
    p.waitForFinished(120000);
    return {p.exitCode(), QString::fromUtf8(p.readAllStandardOutput()), QString::fromUtf8(p.readAllStandardError())};
}

} // namespace

TEST_F(Deploy, CliPushPullRollbackAsAUserTypesThem)
{
    const QString empty = m_tmp.filePath("cli_known_hosts");
    QFile::remove(empty);
    const SshTarget t = target();
    const QStringList common{"--robot", t.host, "--ssh-port", QString::number(t.port), "--user", t.user,
                             "--identity", t.identity_file, "--known-hosts", empty,
                             "--remote-dir", m_remote.dir};
    hm::RobotConfig a, b;
    a.robot_id = "nao-cli-a";
    b.robot_id = "nao-cli-b";
    const QString fileA = m_tmp.filePath("a.xml"), fileB = m_tmp.filePath("b.xml"), bad = m_tmp.filePath("bad.xml");
    ASSERT_TRUE(a.write(fileA.toStdString()).ok());
    ASSERT_TRUE(b.write(fileB.toStdString()).ok());
    {
        QFile f(bad);
        ASSERT_TRUE(f.open(QIODevice::WriteOnly));
        f.write("<hmanager-config version=\"99\"/>");
    }

    CliRun r = cli(QStringList{"push", fileA} + common);
    EXPECT_EQ(r.code, 1); // unknown host key: refused, with the fingerprint and how to accept
    EXPECT_NE(r.err.indexOf(fingerprint()), -1) << r.err.toStdString();
    EXPECT_NE(r.err.indexOf("--accept-new-host-key"), -1) << r.err.toStdString();

    r = cli(QStringList{"push", fileA, "--accept-new-host-key"} + common);
    ASSERT_EQ(r.code, 0) << r.err.toStdString();
    r = cli(QStringList{"push", bad} + common); // refused locally, before connecting
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.indexOf("bad.xml"), -1) << r.err.toStdString();
    r = cli(QStringList{"push", fileB, "--json"} + common);
    ASSERT_EQ(r.code, 0) << r.err.toStdString();
    EXPECT_NE(r.out.indexOf("\"backup\": \"config.xml.bak-"), -1) << r.out.toStdString();

    const QString pulled = m_tmp.filePath("pulled.xml");
    r = cli(QStringList{"pull", "--out", pulled} + common);
    ASSERT_EQ(r.code, 0) << r.err.toStdString();
    EXPECT_EQ(readAll(pulled), readAll(fileB));

    r = cli(QStringList{"rollback", "--list"} + common);
    ASSERT_EQ(r.code, 0) << r.err.toStdString();
    EXPECT_EQ(r.out.trimmed().split('\n').size(), 1);
    r = cli(QStringList{"rollback"} + common);
    ASSERT_EQ(r.code, 0) << r.err.toStdString();
    r = cli(QStringList{"pull", "--out", pulled} + common);
    ASSERT_EQ(r.code, 0) << r.err.toStdString();
    EXPECT_EQ(readAll(pulled), readAll(fileA));

    r = cli({"push", fileA});
    EXPECT_EQ(r.code, 2);
    EXPECT_NE(r.err.indexOf("--robot"), -1);
}
