#include "scene_input.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string_view>

#include "cli_options.h"
#include "tessera/scene_json.h"

namespace tessera::client {

std::string display_name(const std::string& path) {
    return path == "-" ? "<stdin>" : path;
}

namespace {

std::string read_all(int fd, const std::string& name) {
    std::string text;
    char buffer[1 << 16];
    while (true) {
        const ssize_t n = ::read(fd, buffer, sizeof buffer);
        if (n == 0) return text;
        if (n < 0) {
            if (errno == EINTR) continue;
            throw Failure{kExitFailed,
                          "tessera: cannot read " + name + ": " + std::strerror(errno)};
        }
        text.append(buffer, static_cast<std::size_t>(n));
    }
}

std::string read_scene_text(const std::string& path) {
    if (path == "-") return read_all(STDIN_FILENO, display_name(path));
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        throw Failure{kExitFailed, "tessera: cannot read " + path + ": " + std::strerror(errno)};
    }
    struct Closer {
        int fd;
        ~Closer() { ::close(fd); }
    } closer{fd};
    return read_all(fd, path);
}

// NFF comes with a later version: recognised (by extension, or by a first word that is an
// NFF entity) so that it is refused by name rather than reported as malformed JSON.
bool looks_like_nff(std::string_view path, std::string_view text) {
    if (has_extension(path, ".nff")) return true;
    const std::size_t start = text.find_first_not_of(" \t\r\n");
    if (start == std::string_view::npos || text[start] == '{') return false;
    const std::size_t end = std::min(text.find_first_of(" \t\r\n", start), text.size());
    const std::string_view word = text.substr(start, end - start);
    constexpr std::string_view kEntities[] = {"v", "b", "l", "f", "c", "s", "p", "pp"};
    return word.starts_with('#') ||
           std::find(std::begin(kEntities), std::end(kEntities), word) != std::end(kEntities);
}

}  // namespace

std::string describe(const std::string& name, const SceneError& e) {
    if (e.code == ErrorCode::malformed_json && e.line > 0) {
        std::string message = e.message;
        // The library's sentence starts with the place in words; the prefix says it already.
        const std::string place =
            "line " + std::to_string(e.line) + ", column " + std::to_string(e.column) + ": ";
        if (message.starts_with(place)) message.erase(0, place.size());
        return name + ":" + std::to_string(e.line) + ":" + std::to_string(e.column) + ": " +
               message;
    }
    return name + ": " + e.message;
}

Scene load_scene(const std::string& path) {
    const std::string text = read_scene_text(path);
    if (looks_like_nff(path, text)) {
        throw Failure{kExitUsage, "tessera: " + display_name(path) +
                                      ": NFF scenes are not available yet (only JSON)"};
    }
    auto parsed = parse_scene(text);
    if (!parsed) throw Failure{kExitUsage, describe(display_name(path), parsed.error())};
    return std::move(parsed).value();
}

// World refuses only scenes that parse_scene would have refused; reported the same way.
World build_world(const Scene& scene, const std::string& path) {
    try {
        return World(scene);
    } catch (const SceneException& e) {
        throw Failure{kExitUsage, describe(display_name(path), e.error())};
    }
}

}  // namespace tessera::client
