// hmanager: the calibration workbench GUI.
#include "hm/core/allocator.h"
#include "hm/widgets/main_window.h"

#include <QApplication>
#include <QCommandLineParser>
#include <QScreen>
#include <QTimer>

#include <cstdio>

int main(int argc, char *argv[])
{
    hm::keepFreedMemoryForReuse();
    QApplication app(argc, argv);
    QApplication::setApplicationName("hmanager");
    QApplication::setApplicationVersion(HM_VERSION);

    QCommandLineParser parser;
    parser.setApplicationDescription("hmanager: camera calibration workbench for Nao robots.");
    parser.addHelpOption();
    parser.addVersionOption();
    const QCommandLineOption field("field", "Field preset of the simulated robot.", "PRESET", "spl2012");
    const QCommandLineOption seed("truth-seed", "Seed of the simulated robot's hidden truth.", "N", "1");
    const QCommandLineOption shot("screenshot", "Render, save a screenshot of the window to FILE, quit.",
                                  "FILE");
    parser.addOptions({field, seed, shot});
    parser.process(app);

    bool ok = false;
    const quint64 truth_seed = parser.value(seed).toULongLong(&ok);
    if (!ok) {
        std::fprintf(stderr, "hmanager: --truth-seed needs a non-negative integer\n");
        return 2;
    }
    hm::widgets::MainWindow window;
    window.show();
    if (!window.loadRobot(parser.value(field), truth_seed))
        return 1;
    if (parser.isSet(shot)) {
        const QString path = parser.value(shot);
        QTimer::singleShot(300, &window, [&window, path] {
            const bool saved = window.grab().save(path);
            std::fprintf(saved ? stdout : stderr, "%s %s\n", saved ? "screenshot saved to" : "could not save",
                         qPrintable(path));
            QApplication::exit(saved ? 0 : 1);
        });
    }
    return app.exec();
}
