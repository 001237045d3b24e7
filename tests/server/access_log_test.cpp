// The access log's line: time, client, method, target, status, bytes, ms; and a target that
// cannot forge a line.
#include "access_log.h"

#include <gtest/gtest.h>

#include <regex>
#include <vector>

namespace tessera::server {
namespace {

TEST(AccessLog, OneLineWithEveryField) {
    const std::string line =
        format_access_line({"127.0.0.1", "POST", "/v1/render?format=pfm", 200, 12288, 2.414});
    EXPECT_TRUE(std::regex_match(
        line, std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z 127\.0\.0\.1 POST )"
                         R"(/v1/render\?format=pfm 200 12288B 2\.41ms)")))
        << line;
}

TEST(AccessLog, ControlCharactersSpacesAndNonAsciiAreEscaped) {
    const std::string line =
        format_access_line({"::1", "GET", "/a b\r\nFAKE 200\x01\xff", 404, 0, 0});
    EXPECT_EQ(line.find('\n'), std::string::npos);
    EXPECT_EQ(line.find('\r'), std::string::npos);
    EXPECT_NE(line.find(" /a%20b%0D%0AFAKE%20200%01%FF 404 0B "), std::string::npos) << line;
}

TEST(AccessLog, WritesWholeLinesToItsSink) {
    std::vector<std::string> lines;
    AccessLog log([&](std::string_view l) { lines.emplace_back(l); });
    log.write({"127.0.0.1", "GET", "/healthz", 200, 16, 0.1});
    log.write({"127.0.0.1", "GET", "/nope", 404, 80, 0.1});
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0].back(), '\n');
    EXPECT_NE(lines[1].find(" GET /nope 404 80B "), std::string::npos);
}

}  // namespace
}  // namespace tessera::server
