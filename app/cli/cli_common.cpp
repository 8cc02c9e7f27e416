#include "cli_common.h"

#include "hm/core/field_model.h"
#include "hm/core/nao_head.h"
#include "hm/core/units.h"

#include <QJsonDocument>

#include <cmath>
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

QJsonObject placementJson(const hm::Placement &p)
{
    QJsonObject o;
    o["x_mm"] = p.x_mm;
    o["y_mm"] = p.y_mm;
    o["heading_deg"] = hm::radToDeg(p.heading_rad);
    return o;
}

std::optional<hm::Placement> parsePlacement(const QString &text, const hm::FieldModel &field,
                                            const QString &option, QString &error)
{
    const QStringList parts = text.split(',');
    if (parts.size() == 3) {
        bool ok[3] = {false, false, false};
        const double x = parts[0].trimmed().toDouble(&ok[0]);
        const double y = parts[1].trimmed().toDouble(&ok[1]);
        const double heading = parts[2].trimmed().toDouble(&ok[2]);
        if (!ok[0] || !ok[1] || !ok[2] || !std::isfinite(x) || !std::isfinite(y) ||
            !std::isfinite(heading)) {
            error = option + " " + text + ": expected X_MM,Y_MM,HEADING_DEG";
            return std::nullopt;
        }
        return hm::Placement{x, y, hm::degToRad(heading)};
    }
    QStringList names;
    for (const hm::FieldMark &m : field.marks()) {
        if (qstr(m.name) == text)
            return hm::Placement{m.centre.x(), m.centre.y(), 0.0};
        names << qstr(m.name);
    }
    error = option + " " + text + ": neither X_MM,Y_MM,HEADING_DEG nor a mark of the field (" +
            names.join(", ") + ")";
    return std::nullopt;
}

} // namespace hmcli
