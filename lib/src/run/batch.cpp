#include "retime/batch.hpp"

#include <algorithm>
#include <cstring>
#include <map>
#include <atomic>
#include <mutex>
#include <thread>

#include "retime/error.hpp"
#include "retime/gltf_read.hpp"
#include "core/memory_internal.hpp"
#include "boundary/output_files.hpp"
#include "boundary/resources.hpp"
#include "boundary/uri.hpp"
#include "run/batch_context.hpp"

namespace retime {

namespace fs = std::filesystem;

static bool isGltfFile(const fs::path& p) { return formatOf(p).has_value(); }

std::vector<BatchItem> planBatch(const std::vector<fs::path>& inputs, const std::optional<fs::path>& output,
                                 bool inPlace, std::optional<FileFormat> format) {
    if (inputs.empty()) throw Error(ExitCode::Usage, "", "no input files");
    if (inPlace && output) throw Error(ExitCode::Usage, output->string(), "`inPlace` and `output` exclude each other");
    if (!inPlace && !output) throw Error(ExitCode::Usage, "", "an output is required: `output` (or `inPlace`)");
    if (inPlace && format) throw Error(ExitCode::Usage, "", "`format` cannot change files in place");

    // Standard input and output ("-"): one file in, one file out, no folders.
    const bool fromStdin = std::find(inputs.begin(), inputs.end(), fs::path("-")) != inputs.end();
    const bool toStdout = output && *output == "-";
    if ((fromStdin || toStdout) && inputs.size() > 1)
        throw Error(ExitCode::Usage, "", "'-' (standard input or output) takes exactly one input file");
    if (fromStdin && inPlace) throw Error(ExitCode::Usage, "", "`inPlace` cannot rewrite standard input");
    if (fromStdin || toStdout) {
        std::error_code ec;
        if (!fromStdin && fs::is_directory(inputs[0], ec))
            throw Error(ExitCode::Usage, inputs[0].string(),
                        "`output` - (standard output) takes one file, not a folder");
        if (fromStdin && !output)
            throw Error(ExitCode::Usage, "", "an output is required: `output` (- for standard output)");
        if (!fromStdin && !fs::exists(inputs[0], ec))
            throw Error(ExitCode::BadInput, inputs[0].string(), "no such file");
        return {BatchItem{inputs[0], *output}};
    }
    struct Found {
        fs::path file, relative;
    };
    std::vector<Found> found;
    bool single = inputs.size() == 1;
    for (const fs::path& in : inputs) {
        std::error_code ec;
        if (fs::is_directory(in, ec)) {
            single = false;
            std::vector<Found> here;
            for (auto it = fs::recursive_directory_iterator(in, fs::directory_options::skip_permission_denied, ec);
                 !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
                // The path as listed under the directory, never a symlink's target: fs::relative would
                // resolve links and could point the output outside -o.
                if (it->is_regular_file(ec) && isGltfFile(it->path()))
                    here.push_back({it->path(), it->path().lexically_relative(in)});
            if (ec) throw Error(ExitCode::BadInput, in.string(), "cannot list directory: " + ec.message());
            if (here.empty())
                throw Error(ExitCode::BadInput, in.string(),
                            "is a directory with no .gltf, .glb, .vrm or .vrma files in it");
            std::sort(here.begin(), here.end(), [](const Found& a, const Found& b) { return a.relative < b.relative; });
            found.insert(found.end(), here.begin(), here.end());
        } else if (fs::exists(in, ec)) {
            found.push_back({in, in.filename()});
        } else {
            throw Error(ExitCode::BadInput, in.string(), "no such file");
        }
    }
    std::vector<BatchItem> items;
    for (const Found& f : found) {
        BatchItem item{f.file, f.file};
        if (inPlace) {
            // A symlinked input: its target is rewritten and the link stays a link.
            std::error_code ec;
            fs::path target = fs::canonical(f.file, ec);
            if (!ec) item.output = target;
        } else {
            std::error_code ec;
            // A trailing slash names a folder, existing or not.
            if (single && !fs::is_directory(*output, ec) && output->has_filename()) {
                item.output = *output;
            } else {  // an output directory (also for one file, when -o names an existing directory)
                item.output = *output / f.relative;
                item.root = *output;
                // A .vrm or .vrma is a GLB already: --format glb keeps its name.
                if (format && formatOf(item.output) != *format)
                    item.output.replace_extension(*format == FileFormat::Glb ? ".glb" : ".gltf");
            }
        }
        items.push_back(std::move(item));
    }
    if (!single && !inPlace) {
        std::error_code ec;
        if (fs::exists(*output, ec) && !fs::is_directory(*output, ec))
            throw Error(ExitCode::Usage, output->string(), "with several inputs -o must name a directory");
        // No output may land outside -o, lexically or through a symlinked folder inside it.
        const fs::path root = fs::weakly_canonical(*output, ec);
        for (const BatchItem& i : items) {
            const fs::path rel = i.output.lexically_normal().lexically_relative(output->lexically_normal());
            const fs::path real = fs::weakly_canonical(i.output.parent_path(), ec).lexically_relative(root);
            auto escapes = [](const fs::path& r) { return r.empty() || *r.begin() == ".."; };
            if (escapes(rel) || escapes(real.empty() ? fs::path(".") : real))
                throw Error(ExitCode::Usage, i.output.string(), "this output would land outside " + output->string());
        }
        // Two inputs must not write the same output.
        std::vector<fs::path> outs;
        for (const BatchItem& i : items) outs.push_back(i.output.lexically_normal());
        std::sort(outs.begin(), outs.end());
        if (auto d = std::adjacent_find(outs.begin(), outs.end()); d != outs.end())
            throw Error(ExitCode::Usage, d->string(), "two inputs would be written to this same output");
    }
    return items;
}

namespace {

fs::path absoluteNormal(const fs::path& p) {
    std::error_code ec;
    const fs::path a = fs::absolute(p, ec);
    return (ec ? p : a).lexically_normal();
}

// Every input and output of the batch: what no copied image of another file may land on.
std::shared_ptr<const OutputClaims> claimsOf(const std::vector<BatchItem>& items) {
    auto claims = std::make_shared<OutputClaims>();
    if (!items.empty()) claims->root = items[0].root;
    for (const BatchItem& i : items) {
        if (i.input != "-") claims->files.insert(absoluteNormal(i.input));
        if (i.output == "-") continue;
        const fs::path out = absoluteNormal(i.output);
        claims->files.insert(out);
        if (formatOf(out) == FileFormat::Gltf) claims->bufferStems.insert({out.parent_path(), out.stem().string()});
    }
    return claims;
}

bool sameContent(const ReadRoots& a, const std::string& uriA, const ReadRoots& b, const std::string& uriB) {
    try {
        return sameBytes(a.open(uriA, "images"), b.open(uriB, "images"));
    } catch (const std::exception&) {
        return false;
    }
}

// Before anything is written: two files whose outputs would copy different images to the same place.
// The later one in input order fails (exit 4), whatever the job count, so the outcome is the same on
// every run.
std::vector<std::optional<Error>> copyConflicts(const std::vector<BatchItem>& items, const JobOptions& o) {
    std::vector<std::optional<Error>> errors(items.size());
    if (o.write.embedResources || items.size() < 2) return errors;
    struct Claim {
        std::size_t item;
        std::shared_ptr<const ReadRoots> roots;
        std::string uri;
    };
    std::map<fs::path, Claim> copies;
    for (std::size_t i = 0; i < items.size(); ++i) {
        const BatchItem& it = items[i];
        if (it.input == "-" || it.output == "-" || formatOf(it.output) != FileFormat::Gltf) continue;
        Document doc;
        try {
            doc = readDocumentJson(it.input, o.read);
        } catch (const std::exception&) {
            continue;  // processFile says what is wrong with it
        }
        const fs::path outDir = it.output.parent_path().empty() ? fs::path(".") : it.output.parent_path();
        for (const ResourceRef& r : uriResources(doc.json)) {
            if (r.buffer || isRemoteUri(r.uri)) continue;
            const fs::path rel = fs::path(decodeUri(r.uri)).lexically_normal();
            if (rel.empty() || rel.is_absolute() || *rel.begin() == "..") continue;  // the writer refuses those itself
            const std::vector<fs::path> planned = outputFiles(doc, it.output);
            const fs::path dst = absoluteNormal(outDir / rel);
            if (std::find_if(planned.begin() + 1, planned.end(),
                             [&](const fs::path& p) { return absoluteNormal(p) == dst; }) == planned.end())
                continue;
            auto [at, fresh] = copies.emplace(dst, Claim{i, doc.roots, r.uri});
            if (fresh || at->second.item == i || sameContent(*at->second.roots, at->second.uri, *doc.roots, r.uri))
                continue;
            errors[i] =
                Error(ExitCode::BadInput, it.input.string(),
                      r.where() + " uri '" + literalText(r.uri) + "' would be copied to " + literalText(dst.string()) +
                          ", where the output of " + items[at->second.item].input.string() + " puts a different image");
            break;
        }
    }
    return errors;
}

}  // namespace

std::vector<ItemResult> runBatch(const std::vector<BatchItem>& items, const JobOptions& options,
                                 const BatchOptions& batch) {
    int jobs = batch.jobs;
    const bool keepGoing = batch.keepGoing;
    const std::function<void(const Progress&)>& onProgress = batch.onProgress;
    std::vector<ItemResult> results(items.size());
    // Old buffer files are removed once per folder at the end, not folder-wide checks per file.
    DeferredRemovals removals;
    const std::vector<std::optional<Error>> conflicts = copyConflicts(items, options);
    if (jobs < 1) jobs = int(std::max(1u, std::thread::hardware_concurrency()));
    const int requested = jobs;
    jobs = int(std::min<std::size_t>(std::size_t(jobs), std::max<std::size_t>(items.size(), 1)));
    // Threads left over when there are fewer files than jobs work inside each file.
    JobOptions perFile = options;
    perFile.threads = std::max(1, requested / jobs);
    const BatchContext context{claimsOf(items), batch.keepOutputOnGate};
    std::atomic<std::size_t> next{0};
    std::atomic<bool> stop{false};
    std::mutex lock;
    Progress progress;
    progress.total = items.size();

    auto worker = [&] {
        adviseThreadHeap();
        for (;;) {
            std::size_t i = next++;
            if (i >= items.size()) return;
            if (stop) {
                results[i].skipped = true;
                continue;
            }
            if (onProgress) {
                std::lock_guard<std::mutex> g(lock);
                progress.current = items[i].input.string();
                onProgress(progress);
            }
            ItemResult& r = results[i];
            try {
                if (conflicts[i]) throw *conflicts[i];
                r.report = processFile(items[i].input, items[i].output, perFile, context);
            } catch (const GateError& e) {
                r.report = e.report;
                r.error = Error(e.code, items[i].input.string(), e.what());
            } catch (const Error& e) {
                r.error = e;
            } catch (const std::bad_alloc&) {
                r.error = Error(ExitCode::Internal, items[i].input.string(), "out of memory");
            } catch (const std::exception& e) {
                r.error =
                    Error(ExitCode::Internal, items[i].input.string(), std::string("internal error: ") + e.what());
            } catch (...) {
                r.error = Error(ExitCode::Internal, items[i].input.string(), "internal error: unknown exception");
            }
            if (r.error && !keepGoing) stop = true;
            if (onProgress) {
                std::lock_guard<std::mutex> g(lock);
                ++progress.done;
                progress.current = items[i].input.string();
                onProgress(progress);
            }
        }
    };
    if (jobs == 1) {
        worker();
    } else {
        std::vector<std::thread> pool;
        for (int t = 0; t < jobs; ++t) pool.emplace_back(worker);
        for (std::thread& t : pool) t.join();
    }
    return results;
}

}  // namespace retime
