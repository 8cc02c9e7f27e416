#pragma once

namespace hm {

/// Tunes the C library's allocator for image work: frame-sized blocks (a 640x480 float image is
/// 1.2 MB) come from the heap instead of a fresh mapping each, and freed memory is kept for the
/// next frame instead of handed back to the system at every free. Without it glibc maps, faults
/// in and unmaps every such block, and a batch of frames spends a third of its time in the kernel
/// (docs/benchmarks.md, "Refit"). Programs call it once at the start of main, before threads
/// exist; a no-op where the C library is not glibc.
void keepFreedMemoryForReuse();

} // namespace hm
