#pragma once
// Hostile and quirky inputs, each with the outcome the tool must give: crafted accessors (overflowing
// counts, strides and offsets), absurd timings, invalid values, wrong JSON types, and files the Khronos
// validator accepts that a naive loader refuses. The test suite runs every case; make_hostile writes
// them into a folder as fuzzing seeds.
#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace support {

struct HostileCase {
    std::string name;
    std::function<std::filesystem::path(const std::filesystem::path& dir)> make;  // writes the input, returns it
    std::vector<std::string> command;  // subcommand and options; the input and "-o OUT" are added
    int exitCode = 0;
    std::string message;      // must appear in the one-line error (exit != 0)
    bool inputValid = false;  // the validator reports no error on the input (checked too)
};

std::vector<HostileCase> hostileCases();
inline void PrintTo(const HostileCase& c, std::ostream* os) { *os << c.name; }

}  // namespace support
