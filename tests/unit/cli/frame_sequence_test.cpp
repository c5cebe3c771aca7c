// Frame patterns, frame lists, frames on disk and key files, as oiiotool reads patterns and lists.
#include "cli/frame_sequence.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <fstream>

namespace {

using focus::findFramePattern;
using focus::parseFrameList;

TEST(FramePattern, HashIsFourDigitsAndAtOneAsInOiiotool)
{
    EXPECT_EQ(findFramePattern("shot.#.exr")->at(7), "shot.0007.exr");
    EXPECT_EQ(findFramePattern("shot.##.exr")->at(7), "shot.00000007.exr");
    EXPECT_EQ(findFramePattern("shot.@.exr")->at(7), "shot.7.exr");
    EXPECT_EQ(findFramePattern("shot.@@@.exr")->at(7), "shot.007.exr");
    EXPECT_EQ(findFramePattern("shot.%04d.exr")->at(7), "shot.0007.exr");
    EXPECT_EQ(findFramePattern("shot.%d.exr")->at(1234), "shot.1234.exr");
    EXPECT_EQ(findFramePattern("shot.#.exr")->at(12345), "shot.12345.exr");  // wider numbers are not cut
    EXPECT_EQ(findFramePattern("dir/v2_shot_#.exr")->prefix, "dir/v2_shot_");
}

TEST(FramePattern, FramePaddingSetsTheWidthOfHashAndAtOnly)
{
    EXPECT_EQ(findFramePattern("s.#.exr", 2)->at(7), "s.07.exr");
    EXPECT_EQ(findFramePattern("s.@@@@.exr", 6)->at(7), "s.000007.exr");
    EXPECT_EQ(findFramePattern("s.%03d.exr", 6)->at(7), "s.007.exr");
}

TEST(FramePattern, AListBeforeThePatternIsItsFrames)
{
    const auto p = findFramePattern("shot.1001-1100#.exr");
    ASSERT_TRUE(p);
    EXPECT_EQ(p->frameList, "1001-1100");
    EXPECT_EQ(p->at(1001), "shot.1001.exr");
    EXPECT_EQ(findFramePattern("shot.1-3,7,10-20x2@@.exr")->frameList, "1-3,7,10-20x2");
    EXPECT_EQ(findFramePattern("shot.#.exr")->frameList, "");
}

TEST(FramePattern, NamesWithoutOneHaveNone)
{
    for (const char* plain : {"shot.exr", "shot.0001.exr", "50%.exr", "a-b.exr", ""})
        EXPECT_FALSE(findFramePattern(plain)) << plain;
}

TEST(FrameList, RangesStepsComplementsAndLists)
{
    std::vector<int> frames;
    std::string why;
    ASSERT_TRUE(parseFrameList("1001-1004", frames, &why)) << why;
    EXPECT_EQ(frames, (std::vector<int>{1001, 1002, 1003, 1004}));
    ASSERT_TRUE(parseFrameList("1-10x2", frames, &why)) << why;
    EXPECT_EQ(frames, (std::vector<int>{1, 3, 5, 7, 9}));
    ASSERT_TRUE(parseFrameList("1-10y3", frames, &why)) << why;
    EXPECT_EQ(frames, (std::vector<int>{2, 3, 5, 6, 8, 9}));
    ASSERT_TRUE(parseFrameList("1-3,7,10-12", frames, &why)) << why;
    EXPECT_EQ(frames, (std::vector<int>{1, 2, 3, 7, 10, 11, 12}));
    ASSERT_TRUE(parseFrameList("3-1", frames, &why)) << why;
    EXPECT_EQ(frames, (std::vector<int>{3, 2, 1}));
    ASSERT_TRUE(parseFrameList("42", frames, &why)) << why;
    EXPECT_EQ(frames, (std::vector<int>{42}));
}

TEST(FrameList, WhatIsNotOneIsNamed)
{
    std::vector<int> frames;
    for (const auto& [text, named] : std::vector<std::pair<std::string, std::string>>{
             {"1-", "'1-'"}, {"abc", "'abc'"}, {"1-10x0", "'1-10x0'"}, {"1,,2", "''"}, {"-5", "'-5'"},
             {"1-3,2", "frame 2 is listed twice"}, {"0-999999999", "more than"}, {"1234567890", "'1234567890'"},
             {"", "lists no frame"}}) {
        std::string why;
        EXPECT_FALSE(parseFrameList(text, frames, &why)) << text;
        EXPECT_NE(why.find(named), std::string::npos) << text << ": " << why;
    }
}

TEST(FramesOnDisk, AreTheFramesWhoseFilesThePatternNames)
{
    const std::string dir = focus::test::scratchDir();
    for (const char* name : {"s.0003.exr", "s.0001.exr", "s.12345.exr", "s.002.exr", "s.0004.exr.tmp", "t.0005.exr"})
        std::ofstream(dir + "/" + name) << "x";
    EXPECT_EQ(focus::framesOnDisk(*findFramePattern(dir + "/s.#.exr")), (std::vector<int>{1, 3, 12345}));
    EXPECT_EQ(focus::framesOnDisk(*findFramePattern(dir + "/s.@@@.exr")), (std::vector<int>{2, 12345}));
    EXPECT_TRUE(focus::framesOnDisk(*findFramePattern(dir + "/missing/s.#.exr")).empty());
}

TEST(FrameKeys, AreLinearBetweenKeysAndHeldBeyondThem)
{
    const std::string path = focus::test::scratchDir() + "/pull.txt";
    std::ofstream(path) << "# frame focus\n1005 2.0\n\n1015  4.0\n1020\t3\n";
    focus::FrameKeys keys;
    std::string why;
    ASSERT_TRUE(keys.read(path, &why)) << why;
    EXPECT_EQ(keys.at(1001), 2.0);
    EXPECT_EQ(keys.at(1005), 2.0);
    EXPECT_DOUBLE_EQ(keys.at(1010), 3.0);
    EXPECT_DOUBLE_EQ(keys.at(1017.5), 3.5);
    EXPECT_EQ(keys.at(1020), 3.0);
    EXPECT_EQ(keys.at(1100), 3.0);
}

TEST(FrameKeys, ABadLineIsNamed)
{
    const std::string dir = focus::test::scratchDir();
    for (const auto& [text, named] : std::vector<std::pair<std::string, std::string>>{
             {"1 2\n2 x\n", "line 2"}, {"1 2 3\n", "line 1"}, {"5 1\n3 2\n", "frame 3 does not follow frame 5"},
             {"1 nan\n", "line 1"}, {"# nothing\n", "no keys"}}) {
        std::ofstream(dir + "/keys.txt") << text;
        focus::FrameKeys keys;
        std::string why;
        EXPECT_FALSE(keys.read(dir + "/keys.txt", &why)) << text;
        EXPECT_NE(why.find(named), std::string::npos) << why;
        EXPECT_NE(why.find("keys.txt"), std::string::npos) << why;
    }
    focus::FrameKeys keys;
    std::string why;
    EXPECT_FALSE(keys.read(dir, &why));  // a folder
    EXPECT_NE(why.find("no such key file"), std::string::npos) << why;
}

}  // namespace
