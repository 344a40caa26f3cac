#pragma once
// Failures the tool reports to its user, each with the exit code the CLI returns for it. Messages name
// the option that would change the outcome by its field in the option structs, in backticks
// (`maxErrorDegrees`, `repair`); a front end shows its own name for it (withOptionNames). Text from a file
// or from the user (a name, a URI, a path, a value) enters a message through literalText, so that none of it
// can read as such a mark.
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>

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

// `text` with each `field` replaced by name(field), and each doubled backtick (literalText's) shown as one.
std::string withOptionNames(const std::string& text, const std::function<std::string(const std::string&)>& name);

// Text the message quotes rather than composes (a name, URI, path or value from a file or the command line) as
// it is written into a message: each backtick doubled. An option mark is one backtick, a field name without
// backticks and one backtick, so no part of quoted text can read as a mark however its backticks are placed
// (a node named "`inPlace`" is not the flag --in-place); withOptionNames shows the text as it was. Text
// without a backtick is returned as it is.
std::string literalText(std::string_view text);

// Thrown by the pure decoding stages; the I/O layer adds the file name.
struct InputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

}  // namespace retime
