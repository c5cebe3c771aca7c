// Tests of src/io/vdb_inspect.cpp: the check every VDB file passes before OpenVDB reads it.
#include "io/vdb_inspect.h"

#include <gtest/gtest.h>

#include "test_support.h"

using focus::detail::vdbFileProblem;
using focus::test::fileBytes;
using focus::test::sample;
using focus::test::scratchDir;

namespace {

TEST(VdbInspect, TheShippedAndGeneratedFilesPass)
{
    EXPECT_EQ(vdbFileProblem(sample("puff.vdb"), 0), "");
    EXPECT_TRUE(focus::detail::isVdbFile(sample("puff.vdb")));
    EXPECT_FALSE(focus::detail::isVdbFile(sample("scene.exr")));
}

TEST(VdbInspect, EveryCutOfTheHeaderAndMetadataIsRefused)
{
    // Cut anywhere before the first grid's tree, a file claims what it no longer holds.
    const std::string dir = scratchDir(), whole = fileBytes(sample("puff.vdb"));
    for (size_t length = 0; length < 1400; length += 7) {
        SCOPED_TRACE(length);
        const std::string path = dir + "/cut.vdb";
        focus::test::writeFileBytes(path, whole.substr(0, length));
        EXPECT_NE(vdbFileProblem(path, 0), "");
    }
}

TEST(VdbInspect, TheGridsRecordedSizeCountsAgainstTheLimit)
{
    const std::string problem = vdbFileProblem(sample("puff.vdb"), 100 * 1024);
    EXPECT_EQ(problem, "reading its grids (as they record their size) needs about 675 KB, more than the memory "
                       "limit of 100 KB (--maxmem)");
}

TEST(VdbInspect, OtherFilesAreNamedForWhatTheyAre)
{
    const std::string dir = scratchDir();
    EXPECT_EQ(vdbFileProblem(dir, 0), "is a folder, not a VDB file");
    EXPECT_EQ(vdbFileProblem(dir + "/none.vdb", 0), "no such file");
    EXPECT_EQ(vdbFileProblem(sample("scene.exr"), 0), "is not a VDB file");
}

}  // namespace
