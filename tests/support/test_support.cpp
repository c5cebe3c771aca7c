#include "test_support.h"

#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imagecache.h>
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace focus::test {

namespace {
std::string shellQuote(const std::string& s)
{
    std::string q = "'";
    for (char c : s) {
        if (c == '\'')
            q += "'\\''";
        else
            q += c;
    }
    return q + "'";
}
}  // namespace

std::string fileContents(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string scratchDir()
{
    static std::atomic<int> counter{0};
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "focus";
    std::replace(name.begin(), name.end(), '/', '_');  // parameterised tests: "Suite/Test.Case/Param"
    std::string dir = OIIO::Filesystem::temp_directory_path() + "/focus_test_" + std::to_string(getpid()) + "_"
                      + std::to_string(counter++) + "_" + name;
    OIIO::Filesystem::remove_all(dir);
    std::string why;
    OIIO::Filesystem::create_directory(dir, why);
    return dir;
}

RunResult runFocustool(const std::vector<std::string>& args, const std::vector<std::string>& env, int timeout_s)
{
    std::string dir = scratchDir();
    // timeout(1) exits with 124 when the limit passes, 137 when the command then ignores SIGTERM for 5 s.
    std::string cmd = timeout_s > 0 ? "timeout -k 5 " + std::to_string(timeout_s) + " env" : std::string("env");
    for (const auto& e : env)
        cmd += " " + shellQuote(e);
    cmd += " " + shellQuote(FOCUSTOOL_EXE);
    for (const auto& a : args)
        cmd += " " + shellQuote(a);
    cmd += " >" + shellQuote(dir + "/out.txt") + " 2>" + shellQuote(dir + "/err.txt") + " </dev/null";
    int status = std::system(cmd.c_str());
    RunResult r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.timedOut = timeout_s > 0 && (r.exitCode == 124 || r.exitCode == 137);
    r.out = fileContents(dir + "/out.txt");
    r.err = fileContents(dir + "/err.txt");
    OIIO::Filesystem::remove_all(dir);
    return r;
}

RunResult runFocustoolWithFileSizeLimit(const std::vector<std::string>& args, uint64_t limit_bytes)
{
    rlimit previous{};
    getrlimit(RLIMIT_FSIZE, &previous);
    rlimit tight = previous;
    tight.rlim_cur = rlim_t(limit_bytes);
    EXPECT_EQ(setrlimit(RLIMIT_FSIZE, &tight), 0);
    RunResult r = runFocustool(args);
    setrlimit(RLIMIT_FSIZE, &previous);
    return r;
}

std::string fileBytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeFileBytes(const std::string& path, const std::string& bytes)
{
    std::ofstream(path, std::ios::binary) << bytes;
}

std::vector<std::string> folderEntries(const std::string& dir)
{
    std::vector<std::string> files;
    OIIO::Filesystem::get_directory_entries(dir, files);
    for (std::string& f : files)
        f = OIIO::Filesystem::filename(f);
    std::sort(files.begin(), files.end());
    return files;
}

std::string sharedDataDir()
{
    std::string dir = std::string(FOCUS_SHARED_DIR) + "/data";
    return OIIO::Filesystem::is_directory(dir) ? dir : std::string();
}

void writeExr(const OIIO::ImageBuf& buf, const std::string& path)
{
    ASSERT_TRUE(buf.write(path, OIIO::TypeFloat)) << buf.geterror();
}

OIIO::ImageBuf makeImage(int width, int height, const std::vector<std::string>& channels)
{
    OIIO::ImageSpec spec(width, height, int(channels.size()), OIIO::TypeFloat);
    spec.channelnames = channels;
    for (size_t c = 0; c < channels.size(); ++c)
        if (channels[c] == "A")
            spec.alpha_channel = int(c);
        else if (channels[c] == "Z")
            spec.z_channel = int(c);
    OIIO::ImageBuf buf(spec);
    OIIO::ImageBufAlgo::zero(buf);
    return buf;
}

std::string sample(const std::string& name) { return std::string(FOCUS_SOURCE_DIR) + "/samples/" + name; }

focus::Scene loadSample(const std::string& name)
{
    focus::Scene scene;
    std::string why;
    EXPECT_TRUE(focus::loadScene(sample(name), scene, &why)) << why;
    return scene;
}

focus::Lens sceneLens(const focus::Scene& scene, double fNumber, double focus)
{
    focus::Lens lens;
    lens.focalLength_mm = scene.camera.focalLength_mm;
    lens.sensorWidth_mm = scene.camera.sensorWidth_mm;
    lens.sceneUnits = scene.units;
    lens.fNumber = fNumber;
    lens.focusDistance_mm = focus * focus::millimetresPer(scene.units);
    return lens;
}

focus::Lens potmesilLens(double fNumber, double focus_mm)
{
    focus::Lens lens;
    lens.focalLength_mm = 55.0;
    lens.sensorWidth_mm = 30.0;
    lens.fNumber = fNumber;
    lens.focusDistance_mm = focus_mm;
    lens.sceneUnits = focus::LengthUnit::Millimetre;
    return lens;
}

int lineCount(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

OIIO::ImageBuf readBack(const std::string& path)
{
    OIIO::ImageBuf buf(path);
    EXPECT_TRUE(buf.read(0, 0, true, OIIO::TypeFloat)) << buf.geterror();
    OIIO::ImageCache::create(true)->invalidate(OIIO::ustring(path));
    return buf;
}

/// Pixels within `radius_px` of a change of surface id of the pinhole render, at least `radius_px` from the
/// frame's edge (a post-process cannot see past the frame, the thin-lens render can).
std::vector<bool> silhouetteBand(const OIIO::ImageBuf& pinhole, int radius_px)
{
    const int idChannel = pinhole.spec().channelindex("id");
    const int w = pinhole.spec().width, h = pinhole.spec().height;
    auto id = [&](int x, int y) { return pinhole.getchannel(x, y, 0, idChannel); };
    std::vector<bool> band(size_t(w) * h, false);
    for (int y = 0; y + 1 < h; ++y)
        for (int x = 0; x + 1 < w; ++x) {
            if (id(x, y) == id(x + 1, y) && id(x, y) == id(x, y + 1))
                continue;
            for (int dy = -radius_px; dy <= radius_px; ++dy)
                for (int dx = -radius_px; dx <= radius_px; ++dx) {
                    const int bx = x + dx, by = y + dy;
                    if (bx >= radius_px && bx < w - radius_px && by >= radius_px && by < h - radius_px)
                        band[size_t(by) * w + bx] = true;
                }
        }
    return band;
}

/// Mean square of (a − b)·scale over the band's pixels, R, G and B.
double bandMeanSquare(const OIIO::ImageBuf& a, const OIIO::ImageBuf& b, const std::vector<bool>& band,
                      double scale)
{
    double sum = 0.0;
    long long n = 0;
    const int w = b.spec().width, h = b.spec().height;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (band[size_t(y) * w + x])
                for (int c = 0; c < 3; ++c, ++n) {
                    const double d = (double(a.getchannel(x, y, 0, c)) - b.getchannel(x, y, 0, c)) * scale;
                    sum += d * d;
                }
    return sum / double(std::max(1LL, n));
}

}  // namespace focus::test
