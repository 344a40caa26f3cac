#pragma once
// What runBatch (batch.cpp) hands each file's run besides its job: the batch's bookkeeping, which is no
// option of the file's job (jobKey never sees it, and a caller of processFile never sets it).
#include <filesystem>
#include <memory>

#include "retime/gltf_write.hpp"
#include "retime/pipeline.hpp"

namespace retime {

struct BatchContext {
    std::shared_ptr<const OutputClaims> claims;  // the other files of the batch, which no output may overwrite
    bool keepOutputOnGate = false;               // BatchOptions::keepOutputOnGate
};

// processFile (pipeline.hpp) as one file of a batch (pipeline.cpp).
FileReport processFile(const std::filesystem::path& input, const std::filesystem::path& output, const JobOptions& job,
                       const BatchContext& batch);

}  // namespace retime
