#pragma once

#include <functional>

namespace hm {

/// Runs fn(i) for every i in [0, n) on up to `threads` threads (0 = the process default, see
/// setDefaultWorkerThreads). fn(i) must write only outputs of its own index; results then do not
/// depend on the thread count. The calling thread works too; returns when all are done.
void parallelFor(int n, const std::function<void(int)> &fn, int threads = 0);

/// The thread count parallelFor uses by default: the hardware's cores unless set (n >= 1).
void setDefaultWorkerThreads(int n);
int defaultWorkerThreads();

} // namespace hm
