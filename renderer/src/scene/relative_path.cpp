#include "scene/relative_path.h"

#include <vector>

namespace tessera::detail {
namespace {

// The parts of `path` between separators, empty and "." parts left out.
std::vector<std::string_view> parts(std::string_view path, bool backslash) {
    std::vector<std::string_view> out;
    std::size_t start = 0;
    for (std::size_t i = 0; i <= path.size(); ++i) {
        if (i < path.size() && path[i] != '/' && !(backslash && path[i] == '\\')) continue;
        const std::string_view part = path.substr(start, i - start);
        if (!part.empty() && part != ".") out.push_back(part);
        start = i + 1;
    }
    return out;
}

std::string joined(const std::vector<std::string_view>& parts) {
    std::string out;
    for (const std::string_view part : parts) {
        if (!out.empty()) out += '/';
        out += part;
    }
    return out;
}

bool absolute(std::string_view path) {
    if (path.starts_with('/') || path.starts_with('\\')) return true;
    // A drive letter: "C:\x", "c:/x".
    return path.size() >= 2 && path[1] == ':' &&
           ((path[0] >= 'a' && path[0] <= 'z') || (path[0] >= 'A' && path[0] <= 'Z'));
}

}  // namespace

std::optional<std::string> refused_scene_path(std::string_view path) {
    if (path.empty()) return "must not be empty";
    if (path.find('\0') != std::string_view::npos) return "must not contain a NUL character";
    if (absolute(path)) return "must be relative to the scene's folder, not absolute";
    for (const std::string_view part : parts(path, true)) {
        if (part == "..") return "must not contain a '..' part";
    }
    if (path.find('\\') != std::string_view::npos) return "must use '/' between its parts";
    if (parts(path, false).empty()) return "must name a file";
    return std::nullopt;
}

std::string scene_path(std::string_view path) {
    return joined(parts(path, false));
}

std::string folder_of(std::string_view path) {
    const std::size_t slash = path.rfind('/');
    return slash == std::string_view::npos ? std::string() : std::string(path.substr(0, slash + 1));
}

std::optional<std::string> resolve_reference(std::string_view folder, std::string_view reference) {
    if (reference.empty() || absolute(reference) ||
        reference.find('\0') != std::string_view::npos) {
        return std::nullopt;
    }
    std::vector<std::string_view> out = parts(folder, false);
    for (const std::string_view part : parts(reference, true)) {
        if (part != "..") {
            out.push_back(part);
        } else if (out.empty()) {
            return std::nullopt;  // out of the scene's folder
        } else {
            out.pop_back();
        }
    }
    if (out.empty()) return std::nullopt;
    return joined(out);
}

}  // namespace tessera::detail
