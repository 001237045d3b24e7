// The one error a scene can be refused with: what is wrong, and where.
#pragma once

#include <stdexcept>
#include <string>

namespace tessera {

enum class ErrorCode {
    malformed_json,  // the text is not JSON; line and column say where it stops being JSON
    invalid_scene,   // well-formed, but breaks a rule of the scene format; path says where
    malformed_nff,   // an NFF file that cannot be read; line says where
};

// Name of the code as the HTTP API writes it ("malformed_json", "invalid_scene").
const char* code_name(ErrorCode code);

struct SceneError {
    ErrorCode code = ErrorCode::invalid_scene;
    std::string message;  // the whole sentence, place first: "/objects/3/radius: must be ..."
    std::string path;     // JSON Pointer of the offending value ("" for the whole document)
    int line = 0;         // 1-based line in the text (malformed JSON, OBJ or NFF); 0 if none
    int column = 0;       // 1-based column on that line; 0 if none
};

// Thrown by World when handed a scene that validate() would refuse: a programming error at
// the library boundary, since parse_scene() never returns such a scene.
class SceneException : public std::invalid_argument {
  public:
    explicit SceneException(SceneError e)
        : std::invalid_argument(e.message), error_(std::move(e)) {}
    const SceneError& error() const { return error_; }

  private:
    SceneError error_;
};

}  // namespace tessera
