#include "cli_common.h"

#include <QJsonDocument>

#include <cstdio>
#include <unistd.h>

namespace hmcli {

bool parseCommand(QCommandLineParser &parser, const QStringList &args, const QString &command,
                  const QString &summary, int &exit)
{
    parser.setApplicationDescription(summary);
    const QCommandLineOption help({"h", "help"}, "Show this help.");
    parser.addOption(help);
    if (!parser.parse(args)) {
        exit = usage(command, parser.errorText());
        return false;
    }
    if (parser.isSet(help)) {
        QString text = parser.helpText();
        // QCommandLineParser names the program only; say which command this is.
        text.replace(QStringLiteral("Usage: ") + args.value(0),
                     QStringLiteral("Usage: hmanager-cli ") + command);
        std::fputs(qPrintable(text), stdout);
        exit = kOk;
        return false;
    }
    return true;
}

int fail(const QString &command, const QString &message)
{
    std::fprintf(stderr, "hmanager-cli %s: %s\n", qPrintable(command), qPrintable(message));
    return kFailed;
}

int usage(const QString &command, const QString &message)
{
    std::fprintf(stderr, "hmanager-cli %s: %s (see --help)\n", qPrintable(command),
                 qPrintable(message));
    return kUsage;
}

void printJson(const QJsonObject &object)
{
    std::fputs(QJsonDocument(object).toJson(QJsonDocument::Indented).constData(), stdout);
}

Progress::Progress(QString label, bool quiet)
    : m_label(std::move(label)), m_quiet(quiet), m_tty(isatty(fileno(stderr)) != 0)
{
}

void Progress::update(int done, int total)
{
    if (m_quiet || total <= 0)
        return;
    const int percent = 100 * done / total;
    if (m_tty) {
        constexpr int kWidth = 30;
        const int filled = kWidth * done / total;
        std::fprintf(stderr, "\r%s [%s%s] %d/%d", qPrintable(m_label),
                     std::string(std::size_t(filled), '#').c_str(),
                     std::string(std::size_t(kWidth - filled), ' ').c_str(), done, total);
        std::fflush(stderr);
    } else if (percent / 10 != m_last_percent / 10 || done == total) {
        std::fprintf(stderr, "%s: %d/%d\n", qPrintable(m_label), done, total);
    }
    m_last_percent = percent;
}

void Progress::finish()
{
    if (!m_quiet && m_tty)
        std::fputs("\n", stderr);
}

} // namespace hmcli
