#include "tuned_heap.h"

#include <unistd.h>
#include <cstdlib>
#include <cstring>
#include <string>

namespace focus {

void reexecWithTunedHeap(char* const* argv)
{
    constexpr const char* kTunables[][2] = {{"glibc.malloc.hugetlb", "1"},
                                            {"glibc.malloc.mmap_threshold", "33554432"},
                                            {"glibc.malloc.trim_threshold", "268435456"}};
    const char* optOut = std::getenv("FOCUS_TUNED_HEAP");
    if (optOut && std::strcmp(optOut, "0") == 0)
        return;
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    const std::string previous = tunables ? tunables : "";
    std::string wanted = previous;
    for (const auto& [name, value] : kTunables)
        if (previous.find(name) == std::string::npos)  // set by us one exec ago, or by the user: theirs stands
            wanted += (wanted.empty() ? "" : ":") + std::string(name) + "=" + value;
    if (wanted == previous || setenv("GLIBC_TUNABLES", wanted.c_str(), 1) != 0)
        return;
    execv("/proc/self/exe", argv);
    // Still here: the exec failed (no /proc, say). Go on as we were, on glibc's defaults.
    if (tunables)
        setenv("GLIBC_TUNABLES", previous.c_str(), 1);
    else
        unsetenv("GLIBC_TUNABLES");
}

}  // namespace focus
