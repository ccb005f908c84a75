#include "core/text.hpp"

#include <cmath>
#include <cstdio>
#include <gtest/gtest.h>
#include <random>
#include <string>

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

TEST(FormatFixed, AgreesWithPrintfAwayFromTies) {
    // Seeded sweep over magnitudes and signs; values chosen away from exact .5 ties.
    unsigned long long s = 12345;
    for (int i = 0; i < 20000; ++i) {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        double v =
            (static_cast<double>(s >> 11) / 9007199254740992.0 - 0.5) * std::pow(10.0, i % 7);
        for (int d : {0, 1, 3, 5}) {
            char buf[64];
            std::snprintf(buf, sizeof buf, "%.*f", d, v);
            std::string ref(buf);
            if (ref.find('.') != std::string::npos) {
                while (ref.back() == '0')
                    ref.pop_back();
                if (ref.back() == '.')
                    ref.pop_back();
            }
            if (ref == "-0")
                ref = "0";
            double tie = std::abs(v) * std::pow(10.0, d);
            if (std::abs(tie - std::floor(tie) - 0.5) < 1e-6)
                continue;
            ASSERT_EQ(format_fixed(v, d), ref) << v << " with " << d << " decimals";
        }
    }
    EXPECT_EQ(format_fixed(0.0005, 3), "0.001");
    EXPECT_EQ(format_fixed(-2.5, 0), "-3");
    EXPECT_EQ(format_fixed(1e20, 2), "100000000000000000000");
}

// single_line: whatever the input bytes, the output has no control character and no Unicode
// line separator, so it cannot start a new line of G-code, SVG, CSV or a log; printable text
// is unchanged (property over seeded random strings).
TEST(Text, SingleLineNeverLetsALineBreakThrough) {
    std::mt19937 rng(12345);
    for (int trial = 0; trial < 2000; ++trial) {
        std::string s;
        const int n = static_cast<int>(rng() % 40);
        for (int i = 0; i < n; ++i) {
            switch (rng() % 4) {
            case 0:
                s += static_cast<char>(rng() % 0x20); // control
                break;
            case 1:
                s += "\xE2\x80"; // start of U+2028 / U+2029 (or another U+20xx)
                s += static_cast<char>(0xA0 + rng() % 16);
                break;
            default:
                s += static_cast<char>(0x20 + rng() % 0x5F); // printable ASCII
            }
        }
        const std::string out = pdw::single_line(s);
        for (unsigned char c : out)
            ASSERT_TRUE(c >= 0x20 && c != 0x7F) << "control byte " << int(c) << " in " << out;
        ASSERT_EQ(out.find("\xE2\x80\xA8"), std::string::npos);
        ASSERT_EQ(out.find("\xE2\x80\xA9"), std::string::npos);
    }
    EXPECT_EQ(pdw::single_line("plain name; 20 x 20"), "plain name; 20 x 20");
    EXPECT_EQ(pdw::single_line("x\nG28"), "x\\nG28");
}

// Large values at many decimals (scaled past what llround represents) print correctly, without
// undefined behaviour (found by the design fuzzer).
TEST(Text, FormatFixedOfLargeValuesAtManyDecimals) {
    EXPECT_EQ(pdw::format_fixed(1e14, 9), "100000000000000");
    EXPECT_EQ(pdw::format_fixed(-1e14, 9), "-100000000000000");
    EXPECT_EQ(pdw::format_fixed(-9.3e9, 9), "-9300000000");
}

TEST(Text, FormatNumberNeverPrintsANonZeroValueAsZero) {
    EXPECT_EQ(format_number(0.4, 2), "0.4");
    EXPECT_EQ(format_number(0.004, 2), "4.00e-03"); // not "0": "the step to 0 % failed"
    EXPECT_EQ(format_number(0.004, 3), "0.004");
    EXPECT_EQ(format_number(1e308, 3), "1.00e+308"); // never 309 digits
    EXPECT_EQ(format_number(0.0, 2), "0");
    for (double v : {3e-12, 7e-5, 0.009, 0.04, 2.5, 1e6, 3e9})
        for (int d : {0, 1, 2, 3})
            EXPECT_NE(format_number(v, d), "0") << v << " at " << d << " decimals";
}

TEST(Text, ParseShard) {
    int i = -1, n = -1;
    EXPECT_TRUE(parse_shard("2/8", i, n));
    EXPECT_EQ(i, 1);
    EXPECT_EQ(n, 8);
    for (const char* bad : {"", "0/4", "5/4", "1/0", "1-4", "x/4", "3"})
        EXPECT_FALSE(parse_shard(bad, i, n)) << bad;
}
