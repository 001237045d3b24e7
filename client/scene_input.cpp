#include "scene_input.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "tessera/client/disk_files.h"
#include "tessera/client/quick_look.h"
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

bool has_extension_nff(const std::string& path) {
    return path.size() >= 4 && (path.ends_with(".nff") || path.ends_with(".NFF"));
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

namespace {

// Parses `text` (named `name`, the files it names read under `folder`), or throws Failure
// naming `shown`.
SceneInput parse_input(std::string text, const std::string& name, const std::string& folder,
                       const std::string& shown, int threads) {
    DiskFiles disk(folder);
    // JSON or NFF, by the file's extension or else by its first word.
    auto parsed = parse_valid_scene_text(text, name, threads, disk.files());
    if (!parsed) throw Failure{kExitUsage, describe(shown, parsed.error())};
    return {std::move(text), disk.read(), std::move(parsed).value()};
}

std::string base_name(const std::string& path) {
    const std::size_t slash = path.rfind('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

std::string framed_scene_text(const std::string& model, const std::string& reference, int threads,
                              std::vector<SceneWarning>* warnings) {
    // The model alone first, for its bounds; its file is read from disk once more below.
    const std::string folder = folder_of_scene(model);
    const SceneInput alone =
        parse_input(model_only_scene_json(base_name(model)), "", folder, model, threads);
    if (warnings) *warnings = alone.scene.scene().warnings;
    const auto bounds = mesh_bounds(alone.scene.scene());
    if (!bounds) throw Failure{kExitUsage, model + ": no triangles to look at"};
    return framed_scene_json(*bounds, reference);
}

SceneInput load_scene(const std::string& path, int threads) {
    if (path != "-" && is_model_path(path)) {
        // The quick look: the framed scene beside the model, naming it by its file name.
        std::string text = framed_scene_text(path, base_name(path), threads);
        return parse_input(std::move(text), "", folder_of_scene(path), path, threads);
    }
    return parse_input(read_scene_text(path), path, folder_of_scene(path), display_name(path),
                       threads);
}

SceneForServers read_scene_for_servers(const std::string& path, int threads) {
    if (path == "-" || !is_model_path(path)) {
        std::string text = read_scene_text(path);
        if (has_extension_nff(path) || looks_like_nff(text) || !may_name_files(text)) {
            return {std::move(text), {}};
        }
        SceneInput in =
            parse_input(std::move(text), path, folder_of_scene(path), display_name(path), threads);
        return {std::move(in.text), std::move(in.files)};
    }
    SceneInput in = load_scene(path, threads);
    return {std::move(in.text), std::move(in.files)};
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
