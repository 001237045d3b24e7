#include "scene/mesh_file.h"

#include <algorithm>
#include <cctype>

#include "scene/mtl_reader.h"
#include "scene/obj_reader.h"
#include "scene/ply_reader.h"
#include "scene/relative_path.h"
#include "scene/texture_reader.h"

namespace tessera::detail {
namespace {

std::string lower_extension(const std::string& path) {
    const std::size_t dot = path.rfind('.');
    const std::size_t slash = path.rfind('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string ext = path.substr(dot);
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return ext;
}

std::optional<std::string> fetch(const SceneFiles& files, const std::string& path) {
    if (!files) return std::nullopt;
    return files(path);
}

// The texture at scene path `path`, decoded once for every material that names it; false
// (and a warning) where it is missing or no image.
bool load_texture(const std::string& path, const std::string& from, MeshFileContext& c) {
    if (c.textures.count(path)) return true;
    const auto bytes = fetch(c.files, path);
    if (!bytes) {
        c.warnings.push_back(from + ": texture " + path + " not found; its colour alone");
        return false;
    }
    auto texture = read_texture(*bytes);
    if (!texture) {
        c.warnings.push_back(from + ": texture " + path + ": " + texture.error() +
                             "; its colour alone");
        return false;
    }
    c.textures.emplace(path, std::move(texture).value());
    return true;
}

std::string ignored_list(const std::map<std::string, int>& ignored) {
    std::string out;
    int total = 0;
    for (const auto& [keyword, count] : ignored) {
        out += (out.empty() ? "" : ", ") + keyword + " x" + std::to_string(count);
        total += count;
    }
    return std::to_string(total) + (total == 1 ? " statement" : " statements") + " not used (" +
           out + ")";
}

}  // namespace

Expected<bool, MeshFileError> attach_materials(Mesh& mesh, const std::string& folder,
                                               MeshFileContext& c) {
    if (mesh.material_names.empty() && mesh.mtllibs.empty()) return true;
    std::map<std::string, Material> defined;  // by name: a later library's wins
    for (const std::string& lib_name : mesh.mtllibs) {
        const auto path = resolve_reference(folder, lib_name);
        if (!path) {
            c.warnings.push_back("mtllib " + lib_name +
                                 " not read: outside the scene's folder or absolute");
            continue;
        }
        const auto text = fetch(c.files, *path);
        if (!text) {
            c.warnings.push_back("mtllib " + *path + " not found; its materials are grey");
            continue;
        }
        auto lib = read_mtl(*text);
        if (!lib) {
            return Unexpected{MeshFileError{
                *path + " line " + std::to_string(lib.error().line) + ": " + lib.error().message,
                lib.error().line}};
        }
        if (!lib->ignored.empty()) c.warnings.push_back(*path + ": " + ignored_list(lib->ignored));
        for (const std::string& note : lib->notes)
            c.warnings.push_back(*path + " " + note);
        const std::string mtl_folder = folder_of(*path);
        for (MtlMaterial& m : lib->materials) {
            if (!m.map_kd.empty()) {
                const auto texture = resolve_reference(mtl_folder, m.map_kd);
                if (!texture) {
                    c.warnings.push_back(*path + " (" + m.name + "): map_Kd " + m.map_kd +
                                         " not read: outside the scene's folder or absolute");
                } else if (load_texture(*texture, *path + " (" + m.name + ")", c)) {
                    m.material.texture = *texture;
                }
            }
            defined[m.name] = std::move(m.material);
        }
    }
    mesh.materials.assign(mesh.material_names.size(), Material{});
    std::size_t missing = 0;
    std::string first_missing;
    for (std::size_t i = 0; i < mesh.material_names.size(); ++i) {
        const auto it = defined.find(mesh.material_names[i]);
        if (it != defined.end()) {
            mesh.materials[i] = it->second;
        } else if (missing++ == 0) {
            first_missing = mesh.material_names[i];
        }
    }
    // No library read: every triangle takes the mesh's one material, as without mtllib.
    if (defined.empty()) mesh.materials.clear();
    if (missing > 0) {
        c.warnings.push_back(
            std::to_string(missing) + " usemtl material" + (missing == 1 ? "" : "s") +
            " defined by no mtllib (first: " + first_missing + "); the default material instead");
    }
    return true;
}

Expected<Mesh, MeshFileError> read_mesh_file(const std::string& path, MeshFileContext& c) {
    const std::string ext = lower_extension(path);
    if (ext != ".obj" && ext != ".ply") {
        return Unexpected{MeshFileError{path + ": unknown mesh format '" + ext +
                                        "' (the extension chooses the reader: .obj or .ply)"}};
    }
    const auto bytes = fetch(c.files, path);
    if (!bytes) return Unexpected{MeshFileError{path + ": no such file"}};
    if (ext == ".ply") {
        std::vector<SceneWarning> ply_warnings;
        auto mesh = read_ply(*bytes, ply_warnings);
        for (const SceneWarning& w : ply_warnings)
            c.warnings.push_back(path + " " + w.message);
        if (!mesh)
            return Unexpected{MeshFileError{path + " " + mesh.error().message, mesh.error().line}};
        return std::move(mesh).value();
    }
    std::vector<ObjWarning> obj_warnings;
    auto mesh = read_obj(*bytes, c.threads, kObjParallelBytes, &obj_warnings);
    for (const ObjWarning& w : obj_warnings)
        c.warnings.push_back(path + " " + obj_warning_text(w));
    if (!mesh) {
        return Unexpected{MeshFileError{
            path + " line " + std::to_string(mesh.error().line) + ": " + mesh.error().message,
            mesh.error().line}};
    }
    if (auto attached = attach_materials(*mesh, folder_of(path), c); !attached) {
        return Unexpected{attached.error()};
    }
    return std::move(mesh).value();
}

}  // namespace tessera::detail
