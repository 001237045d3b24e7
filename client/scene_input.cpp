#include "scene_input.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "tessera/huge_pages.h"
#include "tessera/nff.h"

namespace tessera::client {

std::string display_name(const std::string& path) {
    return path == "-" ? "<stdin>" : path;
}

namespace {

std::string read_all(int fd, const std::string& name, std::size_t size_hint = 0) {
    std::string text;
    // Room for the whole file at once, in huge pages: growing a 37 MB scene by doubling, a
    // 4 KiB page fault at a time, cost more than parsing it.
    if (size_hint > 0) reserve_huge(text, size_hint);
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

}  // namespace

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
    struct stat st {};
    const bool regular = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
    return read_all(fd, path, regular ? static_cast<std::size_t>(st.st_size) : 0);
}

std::string describe(const std::string& name, const SceneError& e) {
    if (e.code != ErrorCode::malformed_json && e.line > 0 && e.path.empty()) {
        // An NFF error: "line 7 (s): what" becomes "FILE:7: s: what".
        std::string message = e.message;
        const std::string place = "line " + std::to_string(e.line) + " (";
        if (const std::size_t close = message.find("): ", place.size());
            message.starts_with(place) && close != std::string::npos) {
            message = message.substr(place.size(), close - place.size()) + ": " +
                      message.substr(close + 3);
        }
        return name + ":" + std::to_string(e.line) + ": " + message;
    }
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

SceneInput load_scene(const std::string& path, int threads) {
    std::string text = read_scene_text(path);
    // JSON or NFF, by the file's extension or else by its first word.
    auto parsed = parse_valid_scene_text(text, path, threads);
    if (!parsed) throw Failure{kExitUsage, describe(display_name(path), parsed.error())};
    return {std::move(text), std::move(parsed).value()};
}

// World refuses only scenes that parse_scene would have refused; reported the same way.
World build_world(const ValidScene& scene, const std::string& path, int threads) {
    try {
        return World(scene, threads);
    } catch (const SceneException& e) {
        throw Failure{kExitUsage, describe(display_name(path), e.error())};
    }
}

}  // namespace tessera::client
