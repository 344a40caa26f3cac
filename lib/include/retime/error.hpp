#pragma once
// Failures the tool reports to its user, each with the exit code the CLI returns for it. Messages name
// the option that would change the outcome by its field in the option structs, in backticks
// (`maxErrorDegrees`, `repair`); a front end shows its own name for it (withOptionNames).
#include <functional>
#include <stdexcept>
#include <string>

namespace retime {

enum class ExitCode : int {
    Ok = 0,
    Internal = 1,      // a bug or an unexpected system failure
    Usage = 2,         // bad command-line options
    ErrorGate = 3,     // --max-error exceeded; nothing written
    BadInput = 4,      // the input file is missing, unreadable or not a glTF the tool can honour
    OutputFailed = 5,  // the output could not be written (or would overwrite the input)
};

struct Error : std::runtime_error {
    Error(ExitCode code, std::string path, const std::string& message)
        : std::runtime_error(message), code(code), path(std::move(path)) {}
    ExitCode code;
    std::string path;  // the file the problem is about; may be empty
};

// `text` with each `field` replaced by name(field).
std::string withOptionNames(const std::string& text, const std::function<std::string(const std::string&)>& name);

// Thrown by the pure decoding stages; the I/O layer adds the file name.
struct InputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

}  // namespace retime
