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

void Progress::update(int done, int total, const QString &detail)
{
    if (m_quiet || total <= 0)
        return;
    if (!m_clock.isValid())
        m_clock.start();
    const int percent = 100 * done / total;
    QString eta;
    const double elapsed = m_clock.elapsed() / 1000.0;
    if (done > 0 && done < total && elapsed > 1.0)
        eta = QString(" ~%1 s left").arg(int(elapsed * (total - done) / done + 0.5));
    const QString tail = (detail.isEmpty() ? QString() : "  " + detail) + eta;
    if (m_tty) {
        constexpr int kWidth = 30;
        const int filled = kWidth * done / total;
        // Pad so that a shorter line overwrites the end of a longer one.
        std::fprintf(stderr, "\r%s [%s%s] %d/%d%-40s", qPrintable(m_label),
                     std::string(std::size_t(filled), '#').c_str(),
                     std::string(std::size_t(kWidth - filled), ' ').c_str(), done, total,
                     qPrintable(tail));
        std::fflush(stderr);
    } else if (percent / 10 != m_last_percent / 10 || done == total || detail != m_last_detail) {
        std::fprintf(stderr, "%s: %d/%d%s\n", qPrintable(m_label), done, total, qPrintable(tail));
    }
    m_last_percent = percent;
    m_last_detail = detail;
}

void Progress::finish()
{
    if (!m_quiet && m_tty)
        std::fputs("\n", stderr);
}

} // namespace hmcli
