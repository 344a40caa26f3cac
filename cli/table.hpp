#pragma once
// Aligned text tables for terminals and logs: columns padded to their widest cell, headers bold only on a
// terminal without NO_COLOR.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <unistd.h>

namespace cli {

inline bool colour(FILE* f) { return ::isatty(::fileno(f)) && !std::getenv("NO_COLOR"); }

class TextTable {
public:
    explicit TextTable(std::vector<std::string> header) : rows_{std::move(header)} {}
    void add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
    std::string str(const std::string& indent, bool bold) const {
        std::vector<std::size_t> width;
        for (const auto& r : rows_)
            for (std::size_t c = 0; c < r.size(); ++c) {
                if (width.size() <= c) width.push_back(0);
                width[c] = std::max(width[c], r[c].size());
            }
        std::string out;
        for (std::size_t i = 0; i < rows_.size(); ++i) {
            std::string line = indent;
            for (std::size_t c = 0; c < rows_[i].size(); ++c) {
                std::string cell = rows_[i][c];
                if (c + 1 < rows_[i].size()) cell.resize(width[c] + 2, ' ');
                line += cell;
            }
            while (!line.empty() && line.back() == ' ') line.pop_back();
            out += (i == 0 && bold ? "\033[1m" + line + "\033[0m" : line) + "\n";
        }
        return out;
    }

private:
    std::vector<std::vector<std::string>> rows_;
};

}  // namespace cli
