#include "scene/long_strings.h"

#include <gtest/gtest.h>

#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include "scene/json_reader.h"
#include "tessera/scene_json.h"

namespace tessera::detail {
namespace {

// The parts joined (std::string's operator+ on a literal trips a false -Wrestrict in GCC 12).
std::string cat(std::initializer_list<std::string_view> parts) {
    std::string out;
    for (std::string_view p : parts)
        out += p;
    return out;
}

// nlohmann's reading of the literal `quoted` (quotes included), the reference.
std::string reference(const std::string& quoted) {
    return Json::parse(quoted).get<std::string>();
}

TEST(LongStrings, DecodesEveryEscapeAsJsonDoes) {
    const std::vector<std::string> literals{
        R"("plain text, long enough to take the 8-byte path: abcdefghijklmnop")",
        R"("\n\t\r\b\f\/\\\"")",
        R"("v 1 2 3\nf 1 2 3\r\n# comment\tend")",
        R"("\u0041\u00e9\u20AC\u0000\u001f\u007F")",
        R"("\ud83d\ude00 and \uD834\uDD1E")",
        R"("x\"y\\\\\"z\\")",
        R"("")",
    };
    for (const std::string& literal : literals) {
        std::string out = "kept:";
        ASSERT_TRUE(decode_json_string(literal.substr(1, literal.size() - 2), out)) << literal;
        EXPECT_EQ(out, cat({"kept:", reference(literal)})) << literal;
    }
}

TEST(LongStrings, LeavesToNlohmannWhatItDoesNotHandle) {
    const std::vector<std::string> raws{
        R"(bad \x escape)", R"(\u12)",         R"(\u12g4)",          R"(lone \udc00 low)",
        R"(\ud800 alone)",  R"(\ud800\u0041)", "raw\ttab",           "raw\nnewline",
        "\xc3\xa9 UTF-8",   "ends in \\",      "a \"quote\" within",
    };
    for (const std::string& raw : raws) {
        std::string out;
        EXPECT_FALSE(decode_json_string(raw, out)) << raw;
    }
}

TEST(LongStrings, TakesOnlyLongLiteralsAndCountsEveryLiteral) {
    const std::string long_value(100, 'a');
    const std::string text = cat({R"({"k": "short", "long": ")", long_value, R"(", "x\"": 1})"});
    const auto taken = take_long_strings(text, 50);
    ASSERT_TRUE(taken);
    ASSERT_EQ(taken->literals.size(), 1u);
    EXPECT_EQ(taken->literals[0].ordinal, 3u);  // "k", "short", "long", then the value
    EXPECT_EQ(taken->literals[0].value, long_value);
    EXPECT_EQ(taken->text, R"({"k": "short", "long": "", "x\"": 1})");
    EXPECT_FALSE(take_long_strings(text, 101));
    EXPECT_FALSE(take_long_strings(R"({"a": "unterminated)", 2));
}

std::string repeat(std::string_view s, std::size_t n) {
    std::string out;
    for (std::size_t i = 0; i < n; ++i)
        out += s;
    return out;
}

// Documents whose long strings the fast path must read exactly as nlohmann does.
std::vector<std::string> documents() {
    const std::string obj = repeat(R"(v 1 2 3\nv 4 5 6\nv 7 8 9\nf 1 2 3\n)", 40);
    const std::string escapes = repeat(R"(\n\t\r\b\f\/\\\"\u0041\u00e9\u20ac\ud83d\ude00)", 30);
    const std::string mesh = R"({"type": "mesh", "obj": ")";
    return {
        cat({R"({"objects": [)", mesh, obj, R"("}]})"}),
        cat({R"({"objects": [)", mesh, obj, R"("}, )", mesh, obj, R"(\n# second"}, )", mesh, obj,
             R"(\n# third"}]})"}),
        cat({R"({"materials": {")", escapes, R"(": {"color": [1, 0, 0]}}, "objects": []})"}),
        cat({R"({"note": ")", escapes, R"(", "objects": []})"}),
        cat({R"({"note": "non-ASCII é )", repeat("é", 300), R"(", "objects": []})"}),
        cat({R"({"a": ")", repeat("x", 500), R"(", "b": [")", repeat("y", 600), R"(", "z"]})"}),
        cat({R"(")", repeat("top-level string ", 40), R"(")"}),
    };
}

TEST(LongStrings, TheDocumentIsTheOnePlainParsingGives) {
    for (const std::string& text : documents()) {
        const auto plain = parse_json_plain(text);
        ASSERT_TRUE(plain) << plain.error().message;
        // The thresholds take every literal, only the long ones, or none.
        for (std::size_t min_bytes : {std::size_t{0}, std::size_t{1}, std::size_t{200}}) {
            ASSERT_TRUE(take_long_strings(text, min_bytes) || min_bytes > 0) << text;
            const auto fast = parse_json(text, min_bytes);
            ASSERT_TRUE(fast) << fast.error().message;
            EXPECT_EQ(*fast, *plain) << "min_bytes " << min_bytes << ": " << text;
        }
    }
    // The heavy case goes the fast way at the default threshold.
    const std::string heavy = cat({R"({"objects": [{"type": "mesh", "obj": ")",
                                   repeat(R"(v 1 2 3\nf 1 1 1\n)", 5000), R"("}]})"});
    ASSERT_TRUE(take_long_strings(heavy));
    EXPECT_EQ(*parse_json(heavy), *parse_json_plain(heavy));
}

void expect_same_error(const std::string& text, std::size_t min_bytes) {
    const auto plain = parse_json_plain(text);
    const auto fast = parse_json(text, min_bytes);
    ASSERT_FALSE(plain) << text;
    ASSERT_FALSE(fast) << text;
    EXPECT_EQ(fast.error().code, plain.error().code) << text;
    EXPECT_EQ(fast.error().message, plain.error().message) << text;
    EXPECT_EQ(fast.error().line, plain.error().line) << text;
    EXPECT_EQ(fast.error().column, plain.error().column) << text;
    EXPECT_EQ(fast.error().path, plain.error().path) << text;
}

TEST(LongStrings, ErrorsAreThoseOfPlainParsing) {
    const std::string obj = repeat(R"(v 1 2 3\nf 1 1 1\n)", 20);
    const std::string head = cat({"{\n  \"objects\": [{\"type\": \"mesh\", \"obj\": \"", obj});
    const std::vector<std::string> texts{
        cat({head, R"(\x"}]})"}),                 // a bad escape
        cat({head, "\traw tab\"}]})"}),           // a raw control character
        cat({head, R"(\ud800"}]})"}),             // a lone surrogate
        head,                                     // a truncated long string
        cat({head, "\"}]\n, }"}),                 // a syntax error after it
        cat({head, "\"}], \"objects\": 1}"}),     // a duplicate key after it
        cat({head, "\"}], \"x\": 1e999}"}),       // a number beyond a double
        cat({"{\"", obj, "\": 1,\n \"b\": ]}"}),  // a long key, then an error
    };
    for (const std::string& text : texts) {
        for (std::size_t min_bytes : {std::size_t{0}, std::size_t{100}})
            expect_same_error(text, min_bytes);
    }
    std::string with_nul = cat({head, "\"}], \"x\": \"a b\"}"});
    with_nul[with_nul.size() - 4] = '\0';
    expect_same_error(with_nul, 100);
}

TEST(LongStrings, AnObjErrorInALongStringNamesItsLineAndPointer) {
    // The bad face is on line 41; the comments after it make the string long.
    const std::string obj = cat({repeat(R"(v 1 2 3\n)", 40), R"(f 1 2 99\n)",
                                 repeat(R"(# padding to make the string long\n)", 4000)});
    const std::string text =
        cat({R"({"objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1},
        {"type": "mesh", "obj": ")",
             obj, R"("}]})"});
    ASSERT_TRUE(take_long_strings(text));
    for (int threads : {1, 2, 4}) {
        const auto scene = parse_valid_scene(text, threads);
        ASSERT_FALSE(scene);
        EXPECT_EQ(scene.error().message,
                  "/objects/1/obj: line 41: face index 99 is out of range (40 vertices)");
        EXPECT_EQ(scene.error().path, "/objects/1/obj");
        EXPECT_EQ(scene.error().line, 41);
    }
}

}  // namespace
}  // namespace tessera::detail
