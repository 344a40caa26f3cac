// Shards: which part of a sorted list of files this process takes, given as I/N or by a scheduler's
// variables (--shard auto).
#include <algorithm>
#include <cstdlib>
#include <limits>

#include "retime/batch.hpp"

namespace retime {

std::vector<BatchItem> shardOf(const std::vector<BatchItem>& items, std::size_t index, std::size_t count) {
    std::vector<std::size_t> order(items.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return items[a].input.string() < items[b].input.string(); });
    std::vector<bool> mine(items.size(), false);
    for (std::size_t rank = 0; rank < order.size(); ++rank) mine[order[rank]] = rank % count == index;
    std::vector<BatchItem> out;
    for (std::size_t i = 0; i < items.size(); ++i)
        if (mine[i]) out.push_back(items[i]);
    return out;
}

namespace {

// Shard counts past this are no real job array (and keep the arithmetic below far from overflow).
constexpr std::uint64_t kMaxShardNumber = std::uint64_t(1) << 40;

// A non-negative decimal integer, all of `text`; nothing otherwise.
std::optional<std::uint64_t> decimal(const std::string& text) {
    if (text.empty() || text.size() > 13) return std::nullopt;
    std::uint64_t v = 0;
    for (char c : text) {
        if (c < '0' || c > '9') return std::nullopt;
        v = v * 10 + std::uint64_t(c - '0');
    }
    if (v > kMaxShardNumber) return std::nullopt;
    return v;
}

[[noreturn]] void refuse(const std::string& message) { throw Error(ExitCode::Usage, "", "--shard auto: " + message); }

// One scheduler's variables as the environment holds them.
struct Variables {
    const std::function<std::optional<std::string>(const char*)>& lookup;
    std::string scheduler;
    std::vector<std::pair<std::string, std::string>> seen;  // name, value: for messages and the source

    std::optional<std::string> text(const char* name) {
        std::optional<std::string> v = lookup(name);
        if (v && v->empty()) v.reset();
        if (v) seen.emplace_back(name, *v);
        return v;
    }
    std::uint64_t number(const char* name, const std::string& value) {
        const auto v = decimal(value);
        if (!v) refuse(scheduler + "'s " + name + " is '" + value + "', not a non-negative integer");
        return *v;
    }
    std::string source() const {
        std::string s = scheduler + " (";
        for (std::size_t i = 0; i < seen.size(); ++i) s += (i ? ", " : "") + seen[i].first + "=" + seen[i].second;
        return s + ")";
    }
};

// The pair index/count of a scheduler that sets exactly two variables; nothing when neither is set.
std::optional<Shard> pairShard(const std::function<std::optional<std::string>(const char*)>& lookup,
                               const char* scheduler, const char* indexName, const char* countName, bool oneBased,
                               const char* countHint = nullptr) {
    Variables v{lookup, scheduler, {}};
    const auto index = v.text(indexName);
    const auto count = v.text(countName);
    if (!index && !count) return std::nullopt;
    if (!index) refuse(std::string(scheduler) + ": " + countName + " is set but " + indexName + " is not");
    if (!count)
        refuse(std::string(scheduler) + ": " + indexName + " is set but " + countName + " is not" +
               (countHint ? countHint : ""));
    const std::uint64_t n = v.number(countName, *count);
    std::uint64_t i = v.number(indexName, *index);
    if (n == 0) refuse(std::string(scheduler) + "'s " + countName + " is 0");
    if (oneBased) {
        if (i == 0) refuse(std::string(scheduler) + "'s " + indexName + " is 0; it counts from 1");
        --i;
    }
    if (i >= n)
        refuse(std::string(scheduler) + "'s " + indexName + " (" + *index + ") is past " + countName + " (" + *count +
               ")");
    return Shard{std::size_t(i), std::size_t(n), v.source()};
}

// A Slurm job array: task IDs MIN, MIN + STEP, ..., MAX (COUNT of them); a task's shard is its rank.
std::optional<Shard> slurmShard(const std::function<std::optional<std::string>(const char*)>& lookup) {
    Variables v{lookup, "Slurm", {}};
    const auto id = v.text("SLURM_ARRAY_TASK_ID");
    if (!id) return std::nullopt;
    const auto min = v.text("SLURM_ARRAY_TASK_MIN"), max = v.text("SLURM_ARRAY_TASK_MAX"),
               count = v.text("SLURM_ARRAY_TASK_COUNT");
    const auto step = v.text("SLURM_ARRAY_TASK_STEP");
    for (const auto& [value, name] :
         {std::pair{min, "SLURM_ARRAY_TASK_MIN"}, {max, "SLURM_ARRAY_TASK_MAX"}, {count, "SLURM_ARRAY_TASK_COUNT"}})
        if (!value) refuse(std::string("Slurm: SLURM_ARRAY_TASK_ID is set but ") + name + " is not");
    const std::uint64_t i = v.number("SLURM_ARRAY_TASK_ID", *id), lo = v.number("SLURM_ARRAY_TASK_MIN", *min),
                        hi = v.number("SLURM_ARRAY_TASK_MAX", *max), n = v.number("SLURM_ARRAY_TASK_COUNT", *count),
                        s = step ? v.number("SLURM_ARRAY_TASK_STEP", *step) : 1;
    // An array given as a list (--array=1,3,7) has no rank to derive from its IDs: tasks would miss
    // shards or share one, so only a range (with a step) is taken.
    if (n == 0 || s == 0 || hi < lo || (hi - lo) % s != 0 || (hi - lo) / s + 1 != n)
        refuse("the Slurm array is not a range of task IDs (" + v.source() +
               "); give it as --array=MIN-MAX[:STEP], or pass --shard I/N yourself");
    if (i < lo || i > hi || (i - lo) % s != 0) refuse("Slurm's task ID is not one of the array's (" + v.source() + ")");
    return Shard{std::size_t((i - lo) / s), std::size_t(n), v.source()};
}

}  // namespace

Shard parseShard(const std::string& text) {
    const std::size_t slash = text.find('/');
    const auto index = slash == std::string::npos ? std::nullopt : decimal(text.substr(0, slash));
    const auto count = slash == std::string::npos ? std::nullopt : decimal(text.substr(slash + 1));
    if (!index || !count || *count == 0 || *index >= *count)
        throw Error(ExitCode::Usage, "", "--shard '" + text + "' is not I/N with 0 <= I < N (0/4 to 3/4), nor auto");
    return Shard{std::size_t(*index), std::size_t(*count), ""};
}

Shard shardFromEnvironment(const std::function<std::optional<std::string>(const char*)>& variable) {
    std::vector<Shard> found;
    for (std::optional<Shard> s :
         {slurmShard(variable), pairShard(variable, "GitLab", "CI_NODE_INDEX", "CI_NODE_TOTAL", true),
          pairShard(variable, "CircleCI", "CIRCLE_NODE_INDEX", "CIRCLE_NODE_TOTAL", false),
          pairShard(variable, "Buildkite", "BUILDKITE_PARALLEL_JOB", "BUILDKITE_PARALLEL_JOB_COUNT", false),
          pairShard(variable, "Kubernetes", "JOB_COMPLETION_INDEX", "RETIME_SHARD_COUNT", false,
                    " (Kubernetes sets no count: set it to the Job's completions)")})
        if (s) found.push_back(*s);
    if (found.empty())
        refuse(
            "no scheduler's shard variables are set (Slurm arrays: SLURM_ARRAY_TASK_ID and its MIN, MAX, COUNT; "
            "GitLab: "
            "CI_NODE_INDEX, CI_NODE_TOTAL; CircleCI: CIRCLE_NODE_INDEX, CIRCLE_NODE_TOTAL; Buildkite: "
            "BUILDKITE_PARALLEL_JOB, "
            "BUILDKITE_PARALLEL_JOB_COUNT; Kubernetes Indexed Jobs: JOB_COMPLETION_INDEX with RETIME_SHARD_COUNT); "
            "give --shard I/N");
    for (const Shard& s : found)
        if (s.index != found[0].index || s.count != found[0].count)
            refuse("schedulers disagree: " + found[0].source + " gives shard " + std::to_string(found[0].index) + "/" +
                   std::to_string(found[0].count) + ", " + s.source + " gives " + std::to_string(s.index) + "/" +
                   std::to_string(s.count) + "; give --shard I/N");
    return found[0];
}

Shard shardFromEnvironment() {
    return shardFromEnvironment([](const char* name) -> std::optional<std::string> {
        const char* v = std::getenv(name);
        return v ? std::optional<std::string>(v) : std::nullopt;
    });
}

}  // namespace retime
