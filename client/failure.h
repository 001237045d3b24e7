// How a subcommand fails: a message for stderr and the exit status of docs/cli.md.
#pragma once

#include <string>

namespace tessera::client {

constexpr int kExitFailed = 1;  // the work failed: input, output, memory
constexpr int kExitUsage = 2;   // bad usage or an invalid scene

// A failure with its exit status; the message is printed as it is.
struct Failure {
    int exit_code;
    std::string message;
};

}  // namespace tessera::client
