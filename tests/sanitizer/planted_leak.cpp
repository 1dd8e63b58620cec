// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// A planted leak inside oneTBB tasks, for the sanitizer build only (tests/sanitizer/CMakeLists.txt):
// LeakSanitizer must report it with the suppressions of scripts/lsan-suppressions.txt in force.
// A suppression that names a whole library (leak:libtbb.so) matches any frame of the allocation's
// stack, and every allocation in a parallel_for body has libtbb frames below it, so such a
// suppression would hide leaks in sphocc's own code that runs on TBB threads; this test fails
// then.
#include <cstdio>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace {

// Overwritten by every task, so all allocations but the last are unreachable when the process
// exits (a volatile store also keeps the compiler from eliding the allocation).
void* volatile gSink = nullptr;

__attribute__((noinline)) void SphoccPlantedLeakInTbbTask(size_t i) {
    gSink = new char[64 + i % 7];  // never deleted
}

}  // namespace

int main() {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, 4096, 1), [](const auto& range) {
        for (size_t i = range.begin(); i < range.end(); ++i) SphoccPlantedLeakInTbbTask(i);
    });
    std::printf("planted 4096 leaks in TBB tasks\n");
    return 0;
}
