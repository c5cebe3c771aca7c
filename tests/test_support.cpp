#include "test_support.h"

#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebufalgo.h>
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <sstream>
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

std::string slurp(const std::string& path)
{
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}
}  // namespace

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
    r.out = slurp(dir + "/out.txt");
    r.err = slurp(dir + "/err.txt");
    OIIO::Filesystem::remove_all(dir);
    return r;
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

}  // namespace focus::test
