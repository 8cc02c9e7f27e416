#pragma once
// Event-loop helpers for the net tests. Waits end on a condition; the timeout is a safety net
// that turns a hang into a failure, never something a test measures.
#include <QCoreApplication>
#include <QDeadlineTimer>
#include <QThread>

#include <functional>

namespace hmtest {

inline QCoreApplication &app()
{
    static int argc = 1;
    static char name[] = "hm-net-test";
    static char *argv[] = {name, nullptr};
    static QCoreApplication *a = new QCoreApplication(argc, argv);
    return *a;
}

inline bool waitFor(const std::function<bool()> &done, int safety_ms = 60000)
{
    app();
    QDeadlineTimer deadline(safety_ms);
    while (!done()) {
        if (deadline.hasExpired())
            return false;
        QCoreApplication::processEvents(QEventLoop::AllEvents | QEventLoop::WaitForMoreEvents, 20);
    }
    return true;
}

} // namespace hmtest
