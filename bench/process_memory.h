// Resident memory of this process from /proc, for the benchmarks' peaks: the peak restarts when "5" is written
// to clear_refs (Linux), so a run's peak is measured over the memory resident just before it.
#pragma once
#include <malloc.h>

#include <fstream>
#include <string>

namespace focus::bench {

struct Memory {
    static double field(const char* name)
    {
        std::ifstream status("/proc/self/status");
        for (std::string line; std::getline(status, line);)
            if (line.rfind(name, 0) == 0)
                return std::stod(line.substr(std::string(name).size())) * 1024.0;
        return 0.0;
    }
    /// Resident bytes now, with the peak restarted from them.
    static double restart()
    {
        malloc_trim(0);
        std::ofstream("/proc/self/clear_refs") << "5";
        return field("VmRSS:");
    }
    static double peak() { return field("VmHWM:"); }
};

}  // namespace focus::bench
