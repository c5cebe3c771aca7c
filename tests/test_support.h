// Helpers shared by the tests: scratch folders, running focustool, the shared data folder.
#pragma once
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>

namespace focus::test {

/// A fresh, empty folder for the calling test (under the system temp folder).
std::string scratchDir();

struct RunResult {
    int exitCode = -1;
    std::string out;
    std::string err;
    bool timedOut = false;  ///< killed after the run's time limit
};

/// Runs the built focustool with `args` (each shell-quoted here), optional "NAME=value" environment entries and,
/// when timeout_s > 0, a time limit after which it is killed (so a hang fails a test instead of blocking it).
RunResult runFocustool(const std::vector<std::string>& args, const std::vector<std::string>& env = {},
                       int timeout_s = 0);

/// ../shared/data beside the project, or "" when absent (tests then GTEST_SKIP with a message).
std::string sharedDataDir();

/// Writes a float image with the given channel names to an EXR; fails the test on error.
void writeExr(const OIIO::ImageBuf& buf, const std::string& path);

/// A width×height float image with the given channels, all zero.
OIIO::ImageBuf makeImage(int width, int height, const std::vector<std::string>& channels);

}  // namespace focus::test
