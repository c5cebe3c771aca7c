// OpenEXR's damaged-file corpus (../shared/data/openexr-images/damaged: fuzzed and truncated files that once
// made OpenEXR read out of bounds, crash or exhaust memory) through focustool, one test per file: a status from
// 1 to 125, one line on stderr naming the file, no output and no temporary file left, within 10 s. The files
// the readers' fuzzer found (tests/data/) are held to the same rules.
#include "test_support.h"

#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/strutil.h>

#include <algorithm>
#include <cctype>

using focus::test::runFocustool;
using focus::test::scratchDir;

namespace {

std::string damagedDir()
{
    const std::string data = focus::test::sharedDataDir();
    return data.empty() ? std::string() : data + "/openexr-images/damaged";
}

/// The files of `dir` but its README, sorted; none when `dir` is empty.
std::vector<std::string> filesIn(const std::string& dir)
{
    std::vector<std::string> files;
    if (!dir.empty())
        OIIO::Filesystem::get_directory_entries(dir, files);
    files.erase(std::remove_if(files.begin(), files.end(),
                               [](const std::string& f) { return OIIO::Filesystem::filename(f) == "README.rst"; }),
                files.end());
    std::sort(files.begin(), files.end());
    return files;
}

class Damaged : public ::testing::TestWithParam<std::string> {};

TEST_P(Damaged, IsRefusedWithOneLineAndNothingLeftBehind)
{
    const std::string file = GetParam();
    const std::string dir = scratchDir();
    // The hang guard: a file that takes longer than 10 s fails instead of blocking the suite.
    const auto r = runFocustool({file, "--lens:focal=50:fstop=2:focus=2", "--defocus", "-o", dir + "/out.exr"}, {},
                                10);
    ASSERT_FALSE(r.timedOut) << "took longer than 10 s";
    EXPECT_GE(r.exitCode, 1) << r.err;
    EXPECT_LE(r.exitCode, 125) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(OIIO::Strutil::starts_with(r.err, "focustool: ")) << r.err;
    EXPECT_NE(r.err.find(OIIO::Filesystem::filename(file)), std::string::npos) << r.err;
    std::vector<std::string> left;
    OIIO::Filesystem::get_directory_entries(dir, left);
    EXPECT_TRUE(left.empty()) << OIIO::Strutil::join(left, ", ");
    OIIO::Filesystem::remove_all(dir);
}

std::string testName(const ::testing::TestParamInfo<std::string>& info)
{
    std::string name = OIIO::Filesystem::filename(info.param);
    std::replace_if(name.begin(), name.end(), [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); }, '_');
    return name;
}

INSTANTIATE_TEST_SUITE_P(Corpus, Damaged, ::testing::ValuesIn(filesIn(damagedDir())), testName);
// What the fuzzer found (fuzz/read_fuzzer.cpp) is damaged too, and held to the same rules.
INSTANTIATE_TEST_SUITE_P(FuzzerFinds, Damaged, ::testing::ValuesIn(filesIn(std::string(FOCUS_SOURCE_DIR) + "/tests/data")),
                         testName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(Damaged);

TEST(DamagedCorpus, HasTheIssuesNinetyTwoFiles)
{
    if (damagedDir().empty())
        GTEST_SKIP() << "../shared/data is absent: the damaged OpenEXR corpus is not run";
    EXPECT_EQ(filesIn(damagedDir()).size(), 92u);
}

}  // namespace
