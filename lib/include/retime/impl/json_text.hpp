#pragma once
// JSON text the tool writes (reports, manifests, inspect --json, tables) and reads back. Linux file
// names are bytes, not always UTF-8; JSON strings are Unicode. A byte that is not part of valid UTF-8 is
// written as a lone low surrogate escape, "\udcXX" for byte 0xXX (Python's "surrogateescape"
// convention: json.loads then os.fsencode gives the bytes back), and read back into that byte, so any
// name survives a round trip. (The noncharacters U+FDD8..U+FDEF, which this uses internally, are
// escaped the same way, byte by byte.)
#include <string>

#include "retime/document.hpp"

namespace retime {

// Serializes like Json::dump, with the escapes above instead of failing on invalid UTF-8.
std::string dumpJson(const Json& j, int indent = -1);
// Parses text dumpJson wrote (or any JSON), turning the escapes back into bytes. Throws InputError.
Json parseJsonText(const std::string& text);

}  // namespace retime
