#include "multipart_body.h"

#include <algorithm>
#include <cctype>

#include "ascii_lower.h"

namespace tessera::server {

namespace {

// The scene part's type: an NFF or JSON type as given; else, by its file name, NFF for
// ".nff"; else "" (sniffed, as a plain body of another type is). curl -F sends files as
// application/octet-stream.
std::string scene_type(const std::string& filename, const std::string& content_type) {
    const std::string type = ascii_lower(content_type.substr(0, content_type.find(';')));
    if (type == "text/x-nff" || type == "application/x-nff" || type == "application/json") {
        return type;
    }
    if (ascii_lower(filename).ends_with(".nff")) return "text/x-nff";
    return {};
}

}  // namespace

std::optional<std::string> bad_file_path(std::string_view name) {
    if (name.empty()) return "a file's part needs a name: its path as the scene gives it";
    const bool drive =
        name.size() >= 2 && name[1] == ':' && std::isalpha(static_cast<unsigned char>(name[0]));
    if (name.front() == '/' || drive) return "an absolute path; name it relative to the scene";
    for (const char c : name) {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20 || u == 0x7f) return "a control character in the name";
        if (c == '\\') return "a backslash in the name; separate folders with '/'";
    }
    std::size_t start = 0;
    while (true) {
        const std::size_t slash = std::min(name.find('/', start), name.size());
        const std::string_view segment = name.substr(start, slash - start);
        if (segment.empty()) return "an empty folder name ('//', or '/' at the end)";
        if (segment == "..") return "'..' in the path; name files inside the scene's folder";
        if (segment == ".") return "'.' in the path; name it as the scene does, without './'";
        if (slash == name.size()) return std::nullopt;
        start = slash + 1;
    }
}

bool MultipartCollector::begin(const std::string& name, const std::string& filename,
                               const std::string& content_type) {
    if (!names_.insert(name).second) {
        error_ = bad_part(name, "given twice");
        return false;
    }
    if (name == "scene") {
        has_scene_ = true;
        body_.content_type = scene_type(filename, content_type);
        current_ = &body_.scene;
        return true;
    }
    if (auto why = bad_file_path(name)) {
        error_ = bad_part(name, *why);
        return false;
    }
    current_ = &body_.files[name];
    return true;
}

bool MultipartCollector::append(const char* data, std::size_t length) {
    if (current_ == nullptr) return false;  // bytes before any part's headers
    current_->append(data, length);
    return true;
}

void MultipartCollector::drop() {
    std::string().swap(body_.scene);
    for (auto& [name, bytes] : body_.files)
        std::string().swap(bytes);
}

Expected<SceneBody, ApiError> MultipartCollector::finish() && {
    if (error_) return Unexpected{*error_};
    if (!has_scene_) {
        std::string sent;
        for (const std::string& name : names_)
            sent += (sent.empty() ? "" : ", ") + name;
        return Unexpected{bad_part("scene",
                                   "missing: a multipart body needs a part named "
                                   "\"scene\" (parts sent: " +
                                       (sent.empty() ? "none" : sent) + ")")};
    }
    return std::move(body_);
}

SceneFiles PartFiles::files() {
    return [this](const std::string& path) -> std::optional<std::string> {
        {
            const std::lock_guard lock(mutex_);
            asked_.insert(path);
        }
        const auto it = files_.find(path);
        if (it == files_.end()) return std::nullopt;
        return it->second;
    };
}

std::vector<std::string> PartFiles::unreferenced() const {
    const std::lock_guard lock(mutex_);
    std::vector<std::string> names;
    for (const auto& [name, bytes] : files_) {
        if (!asked_.contains(name)) names.push_back(name);
    }
    return names;
}

std::string unreferenced_part_warning(const std::string& name) {
    return "part \"" + name + "\" was sent, but the scene names no such file: it was not read";
}

}  // namespace tessera::server
