// --shard: I/N parsing and the shards schedulers hand out through their variables.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "retime/batch.hpp"

using namespace retime;

namespace {

Shard fromVariables(const std::map<std::string, std::string>& vars) {
    return shardFromEnvironment([&](const char* name) -> std::optional<std::string> {
        auto it = vars.find(name);
        return it == vars.end() ? std::nullopt : std::optional<std::string>(it->second);
    });
}

std::string refusal(const std::map<std::string, std::string>& vars) {
    try {
        fromVariables(vars);
    } catch (const Error& e) {
        EXPECT_EQ(e.code, ExitCode::Usage);
        return e.what();
    }
    ADD_FAILURE() << "no refusal";
    return "";
}

}  // namespace

TEST(Shard, ParsesIOverN) {
    const Shard s = parseShard("2/5");
    EXPECT_EQ(s.index, 2u);
    EXPECT_EQ(s.count, 5u);
    EXPECT_TRUE(s.source.empty());
    for (const char* bad : {"5/5", "1/0", "1", "/3", "a/3", "-1/3", "1/3/4", " 1/3", "1/3 ", "99999999999999999/3"})
        EXPECT_THROW(parseShard(bad), Error) << bad;
}

TEST(Shard, EachSchedulerGivesItsTasksOneShardEach) {
    struct Case {
        const char* name;
        std::function<std::map<std::string, std::string>(int task)> vars;
    };
    const int n = 4;
    const std::vector<Case> cases = {
        {"slurm",
         [](int t) {
             return std::map<std::string, std::string>{{"SLURM_ARRAY_TASK_ID", std::to_string(t)},
                                                       {"SLURM_ARRAY_TASK_MIN", "0"},
                                                       {"SLURM_ARRAY_TASK_MAX", "3"},
                                                       {"SLURM_ARRAY_TASK_COUNT", "4"}};
         }},
        {"slurm offset and step",
         [](int t) {
             return std::map<std::string, std::string>{{"SLURM_ARRAY_TASK_ID", std::to_string(10 + 5 * t)},
                                                       {"SLURM_ARRAY_TASK_MIN", "10"},
                                                       {"SLURM_ARRAY_TASK_MAX", "25"},
                                                       {"SLURM_ARRAY_TASK_COUNT", "4"},
                                                       {"SLURM_ARRAY_TASK_STEP", "5"}};
         }},
        {"gitlab",
         [](int t) {
             return std::map<std::string, std::string>{{"CI_NODE_INDEX", std::to_string(t + 1)},
                                                       {"CI_NODE_TOTAL", "4"}};
         }},
        {"circleci",
         [](int t) {
             return std::map<std::string, std::string>{{"CIRCLE_NODE_INDEX", std::to_string(t)},
                                                       {"CIRCLE_NODE_TOTAL", "4"}};
         }},
        {"buildkite",
         [](int t) {
             return std::map<std::string, std::string>{{"BUILDKITE_PARALLEL_JOB", std::to_string(t)},
                                                       {"BUILDKITE_PARALLEL_JOB_COUNT", "4"}};
         }},
        {"kubernetes",
         [](int t) {
             return std::map<std::string, std::string>{{"JOB_COMPLETION_INDEX", std::to_string(t)},
                                                       {"RETIME_SHARD_COUNT", "4"}};
         }},
    };
    for (const Case& c : cases) {
        std::set<std::size_t> indices;
        for (int t = 0; t < n; ++t) {
            const Shard s = fromVariables(c.vars(t));
            EXPECT_EQ(s.count, 4u) << c.name;
            EXPECT_EQ(s.index, std::size_t(t)) << c.name;
            EXPECT_FALSE(s.source.empty()) << c.name;
            indices.insert(s.index);
        }
        EXPECT_EQ(indices.size(), 4u) << c.name;
    }
}

TEST(Shard, RefusesWhatNamesNoShardOrTwo) {
    EXPECT_NE(refusal({}).find("no scheduler's shard variables"), std::string::npos);
    EXPECT_NE(refusal({{"CI_NODE_INDEX", ""}, {"CI_NODE_TOTAL", ""}}).find("no scheduler's"),
              std::string::npos);  // empty = unset
    EXPECT_NE(refusal({{"CI_NODE_INDEX", "2"}}).find("CI_NODE_TOTAL is not"), std::string::npos);
    EXPECT_NE(refusal({{"CI_NODE_INDEX", "0"}, {"CI_NODE_TOTAL", "4"}}).find("counts from 1"), std::string::npos);
    EXPECT_NE(refusal({{"CIRCLE_NODE_INDEX", "4"}, {"CIRCLE_NODE_TOTAL", "4"}}).find("is past"), std::string::npos);
    EXPECT_NE(refusal({{"BUILDKITE_PARALLEL_JOB", "x"}, {"BUILDKITE_PARALLEL_JOB_COUNT", "4"}})
                  .find("not a non-negative integer"),
              std::string::npos);
    EXPECT_NE(refusal({{"JOB_COMPLETION_INDEX", "1"}}).find("RETIME_SHARD_COUNT is not"), std::string::npos);
    EXPECT_NE(
        refusal(
            {{"CI_NODE_INDEX", "1"}, {"CI_NODE_TOTAL", "2"}, {"CIRCLE_NODE_INDEX", "1"}, {"CIRCLE_NODE_TOTAL", "2"}})
            .find("schedulers disagree"),
        std::string::npos);
    // A Slurm array given as a list has no ranks: tasks 1, 3 and 7 would miss shards.
    EXPECT_NE(refusal({{"SLURM_ARRAY_TASK_ID", "3"},
                       {"SLURM_ARRAY_TASK_MIN", "1"},
                       {"SLURM_ARRAY_TASK_MAX", "7"},
                       {"SLURM_ARRAY_TASK_COUNT", "3"}})
                  .find("not a range"),
              std::string::npos);
    EXPECT_NE(refusal({{"SLURM_ARRAY_TASK_ID", "3"}}).find("SLURM_ARRAY_TASK_MIN is not"), std::string::npos);
    // Two schedulers naming the same shard agree.
    const Shard same = fromVariables(
        {{"CI_NODE_INDEX", "2"}, {"CI_NODE_TOTAL", "2"}, {"CIRCLE_NODE_INDEX", "1"}, {"CIRCLE_NODE_TOTAL", "2"}});
    EXPECT_EQ(same.index, 1u);
}
