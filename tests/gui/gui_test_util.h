#pragma once
// Helpers of the GUI tests. A wait ends on its condition; the safety timeout turns a hang into a
// failure and is never what a test measures.
#include <QElapsedTimer>
#include <QTest>

#include <functional>

namespace hmtest {

inline bool waitUntil(const std::function<bool()> &done, int safety_ms = 60000)
{
    QElapsedTimer t;
    t.start();
    while (!done()) {
        if (t.elapsed() > safety_ms)
            return false;
        QTest::qWait(20);
    }
    return true;
}

} // namespace hmtest
