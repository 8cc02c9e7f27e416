#include "hm/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace hm {

namespace {
std::atomic<int> g_default_threads{0};
}

void setDefaultWorkerThreads(int n)
{
    g_default_threads = std::max(1, n);
}

int defaultWorkerThreads()
{
    const int set = g_default_threads.load();
    if (set > 0)
        return set;
    return std::max(1, int(std::thread::hardware_concurrency()));
}

void parallelFor(int n, const std::function<void(int)> &fn, int threads)
{
    if (n <= 0)
        return;
    const int t = std::min(n, threads > 0 ? threads : defaultWorkerThreads());
    if (t <= 1) {
        for (int i = 0; i < n; ++i)
            fn(i);
        return;
    }
    std::atomic<int> next{0};
    auto work = [&] {
        for (int i = next++; i < n; i = next++)
            fn(i);
    };
    std::vector<std::thread> pool;
    pool.reserve(std::size_t(t - 1));
    for (int k = 1; k < t; ++k)
        pool.emplace_back(work);
    work();
    for (std::thread &th : pool)
        th.join();
}

} // namespace hm
