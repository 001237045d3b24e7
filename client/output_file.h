// An output file that appears complete or not at all. The bytes go to a temporary file in
// the target's directory (".NAME.tmp-XXXXXX"), which is renamed onto the target only once
// everything is written and flushed; a failed, cancelled or interrupted render removes it
// (a killed process leaves only that hidden temporary, never a partial NAME). "-" is
// standard output, written as it is; so is a path that names a device or a pipe.
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>

namespace tessera::client {

// Why the output could not be written; the message names the path and the cause.
class OutputError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

class OutputFile {
  public:
    // Creates the temporary file now, so that an unwritable path fails before the work.
    // Throws OutputError.
    explicit OutputFile(std::string path);
    ~OutputFile();  // removes the temporary unless committed

    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;

    const std::string& path() const { return path_; }

    // Writes `bytes`, flushes them to disk and renames the temporary onto the path. Throws
    // OutputError; the temporary is gone either way.
    void commit(std::span<const std::uint8_t> bytes);

    // Removes the temporary (also what the destructor does).
    void discard() noexcept;

  private:
    std::string path_;
    std::string temp_path_;  // empty for standard output, or once committed or discarded
    int fd_ = -1;
    bool in_place_ = false;  // a device or a pipe, written directly
};

}  // namespace tessera::client
