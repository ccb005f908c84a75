#include "core/text.hpp"

#include <gtest/gtest.h>

using namespace pdw;

TEST(FormatFixed, StripsTrailingZerosAndNegativeZero) {
    EXPECT_EQ(format_fixed(1.5, 3), "1.5");
    EXPECT_EQ(format_fixed(2.0, 3), "2");
    EXPECT_EQ(format_fixed(-0.0001, 3), "0");
    EXPECT_EQ(format_fixed(0.12345, 5), "0.12345");
    EXPECT_EQ(format_fixed(123.4567, 2), "123.46");
}

TEST(NearestWord, SuggestsCloseKeysOnly) {
    std::vector<std::string> keys = {"pitch_mm", "rows", "columns", "overhang_mm"};
    EXPECT_EQ(nearest_word("pitch", keys), "pitch_mm");
    EXPECT_EQ(nearest_word("colums", keys), "columns");
    EXPECT_EQ(nearest_word("zzzzzzzzzz", keys), "");
    EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
}
