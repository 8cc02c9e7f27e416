#pragma once

#include <QCommandLineParser>
#include <QElapsedTimer>
#include <QJsonObject>
#include <QString>
#include <QStringList>

#include <optional>
#include <string>

namespace hm {
class FieldModel;
struct Placement;
} // namespace hm

namespace hmcli {

/// What a command returns to main(): 0 success, 1 failure of the work, 2 bad usage.
enum ExitCode { kOk = 0, kFailed = 1, kUsage = 2 };

/// Parses a command's arguments; on --help prints the help and returns kOk through `exit`;
/// on a bad option prints a one-line reason and returns kUsage through `exit`.
bool parseCommand(QCommandLineParser &parser, const QStringList &args, const QString &command,
                  const QString &summary, int &exit);

/// Prints "hmanager-cli <command>: <message>" on stderr and returns kFailed.
int fail(const QString &command, const QString &message);
int usage(const QString &command, const QString &message);

/// Prints a JSON object on stdout, indented.
void printJson(const QJsonObject &object);

/// Where a robot is put down: NAME, a mark of the field file, facing the opponent goal (heading
/// 0); or X_MM,Y_MM,HEADING_DEG in the field frame. `option` names the option in the error.
std::optional<hm::Placement> parsePlacement(const QString &text, const hm::FieldModel &field,
                                            const QString &option, QString &error);

/// A placement as JSON: x_mm, y_mm, heading_deg.
QJsonObject placementJson(const hm::Placement &p);

/// The most radial sweeps from separate spots one set takes (calibrate --radial-placement,
/// simulate --placement).
constexpr int kMaxRadialSweepSpots = 4;

/// A progress indicator on stderr: a bar that redraws itself on a terminal, plain lines otherwise.
class Progress
{
public:
    Progress(QString label, bool quiet);
    void update(int done, int total) { update(done, total, QString()); }
    /// With what is being worked on now and, once some work is done, an estimate of time left.
    void update(int done, int total, const QString &detail);
    void finish();

private:
    QString m_label;
    bool m_quiet;
    bool m_tty;
    int m_last_percent = -1;
    QString m_last_detail;
    QElapsedTimer m_clock;
};

inline std::string str(const QString &s) { return s.toStdString(); }
inline QString qstr(const std::string &s) { return QString::fromStdString(s); }

} // namespace hmcli
