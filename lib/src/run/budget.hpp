#pragma once
// The memory and work a run of one file will need, estimated from the glTF JSON before anything large is
// allocated (internal): a 1 KB file can declare accessors of 2^26 zero elements that every channel reads,
// a retiming can ask for a grid of tens of millions of frames, and a mesh can name thousands of morph
// targets, each of them measured at every key. Those are refused with the estimate and the way out
// instead of running until the system kills the process.
#include <cstdint>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "retime/pipeline.hpp"

namespace retime {

// One contribution to the estimate, described for the refusal message ("8 channels x 2^26 keys decoded").
struct BudgetTerm {
    std::string what;
    double bytes = 0.0;  // peak memory it holds
};

struct Budget {
    std::vector<BudgetTerm> terms;  // memory, largest first once estimated
    double bytes = 0.0;             // their sum: the run's estimated peak beyond the document itself
    double work = 0.0;              // measuring steps: vertices (and morph targets) evaluated, times times
    std::string workWhat;           // the largest measuring term, described ("2000 morph targets x ...")
    double pageBytes = 0.0;         // of `bytes`, the report page's (JobOptions::pagePanels)
};

// What running `o` on the selected animations of `doc` needs: decoded source keys (each sampler's
// accessors read once, every channel's decoded keys), output keys (the retime plan's estimate, held as
// tracks and as the encoded buffer), and, when measuring, the skins' and morph targets' vertices and the
// work of playing them at every sampled time; with a report page (JobOptions::pagePanels), its panels (the
// curves decoded again and sampled, the SVG text held) and the rows of the channels past its cap.
Budget estimateBudget(const Document& doc, const std::set<std::size_t>& chosen, const JobOptions& o);

// Error(Usage) naming the estimate, the limit (`maxMemory`, `maxWork`) and the ways out when the
// budget is over either.
void checkBudget(const Document& doc, const std::set<std::size_t>& chosen, const JobOptions& o,
                 const std::filesystem::path& input);

// "8.2 GB", "512 MB": sizes in a refusal, in powers of 1024 like --max-memory's suffixes.
std::string budgetBytes(double bytes);

}  // namespace retime
