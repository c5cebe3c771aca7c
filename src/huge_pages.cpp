#include "focus/huge_pages.h"

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

namespace focus {

void reexecWithHugePages(char* const* argv)
{
    constexpr const char* kTunable = "glibc.malloc.hugetlb";
    const char* optOut = std::getenv("FOCUS_HUGE_PAGES");
    if (optOut && std::strcmp(optOut, "0") == 0)
        return;
    const char* tunables = std::getenv("GLIBC_TUNABLES");
    if (tunables && std::strstr(tunables, kTunable))
        return;  // already set, by us one exec ago or by the user
    const std::string previous = tunables ? tunables : "";
    const std::string wanted = (previous.empty() ? "" : previous + ":") + kTunable + "=1";
    if (setenv("GLIBC_TUNABLES", wanted.c_str(), 1) != 0)
        return;
    execv("/proc/self/exe", argv);
    // Still here: the exec failed (no /proc, say). Go on as we were, on small pages.
    if (tunables)
        setenv("GLIBC_TUNABLES", previous.c_str(), 1);
    else
        unsetenv("GLIBC_TUNABLES");
}

}  // namespace focus
