// Helpers shared by the tests: scratch folders, running focustool, the shared data folder.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <OpenImageIO/imagebuf.h>

#include "focus/lens.h"
#include "focus/scene.h"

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

/// runFocustool with the process's file-size limit (RLIMIT_FSIZE) at `limit_bytes`: a full disk, as far as the
/// writes it makes can tell. SIGXFSZ is ignored by focustool, so a write past the limit fails with EFBIG.
RunResult runFocustoolWithFileSizeLimit(const std::vector<std::string>& args, uint64_t limit_bytes);

/// The bytes of the file at `path` ("" when it cannot be read), and a file of `bytes`.
std::string fileBytes(const std::string& path);
void writeFileBytes(const std::string& path, const std::string& bytes);

/// The names of the entries of folder `dir`, hidden ones too, sorted.
std::vector<std::string> folderEntries(const std::string& dir);

/// ../shared/data beside the project, or "" when absent (tests then GTEST_SKIP with a message).
std::string sharedDataDir();

/// Writes a float image with the given channel names to an EXR; fails the test on error.
void writeExr(const OIIO::ImageBuf& buf, const std::string& path);

/// A width×height float image with the given channels, all zero.
OIIO::ImageBuf makeImage(int width, int height, const std::vector<std::string>& channels);

/// The path of a bundled sample: FOCUS_SOURCE_DIR/samples/NAME.
std::string sample(const std::string& name);

/// The scene samples/NAME; fails the test when it does not load.
focus::Scene loadSample(const std::string& name);

/// The scene camera's lens at f/fNumber focused at `focus` (scene units).
focus::Lens sceneLens(const focus::Scene& scene, double fNumber, double focus);

/// The 55 mm lens on 30 mm film of Potmesil's test scene, in its millimetre scene units.
focus::Lens potmesilLens(double fNumber, double focus_mm);

/// Lines in a tool's stderr.
int lineCount(const std::string& s);

/// The bytes of a file; empty when it cannot be read.
std::string fileContents(const std::string& path);

/// An image file read back as float; fails the test when it cannot be read. The image cache forgets the file,
/// so a later run that rewrites it is read afresh.
OIIO::ImageBuf readBack(const std::string& path);

/// Pixels within `radius_px` of a change of surface id of the pinhole render, at least `radius_px` from the
/// frame's edge (a post-process cannot see past the frame, the thin-lens render can).
std::vector<bool> silhouetteBand(const OIIO::ImageBuf& pinhole, int radius_px);

/// Mean square of (a − b)·scale over the band's pixels, R, G and B.
double bandMeanSquare(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, const std::vector<bool>& band,
                      double scale = 1.0);

}  // namespace focus::test
