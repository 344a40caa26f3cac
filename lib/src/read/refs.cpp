#include "read/refs.hpp"

#include "read/json_check.hpp"
#include "core/lookup.hpp"

#include <algorithm>

namespace retime {

int indexOf(const Json& ref) { return ref.is_number_integer() ? ref.get<int>() : -1; }

AnimationOnly animationOnly(const Json& j, const std::set<std::size_t>& animations, const std::set<std::size_t>& keep) {
    const std::size_t accessorCount = arraySize(j, "accessors");
    const std::size_t viewCount = arraySize(j, "bufferViews");
    auto mark = [](std::vector<bool>& v) {
        return [&v](const Json& ref) {
            int i = indexOf(ref);
            if (i >= 0 && std::size_t(i) < v.size()) v[std::size_t(i)] = true;
        };
    };
    std::vector<bool> usedElsewhere(accessorCount, false), usedByThem(accessorCount, false);
    forEachNonAnimationAccessorRef(j, mark(usedElsewhere));
    if (j.contains("animations"))
        for (std::size_t a = 0; a < required(j, "animations").size(); ++a)
            forEachSamplerAccessorRef(required(j, "animations")[a],
                                      mark(animations.count(a) ? usedByThem : usedElsewhere));
    AnimationOnly r;
    r.accessors.resize(accessorCount);
    for (std::size_t i = 0; i < accessorCount; ++i)
        r.accessors[i] = usedByThem[i] && !usedElsewhere[i] && !keep.count(i);

    // bufferViews that only those accessors read (views unused to begin with are not theirs).
    std::vector<bool> viewUsedByThem(viewCount, false), viewUsedElsewhere(viewCount, false);
    std::size_t ai = 0;
    forEachIn(j, "accessors", [&](const Json& a) {
        forEachViewOfAccessor(a, mark(r.accessors[ai++] ? viewUsedByThem : viewUsedElsewhere));
    });
    forEachIn(j, "images", [&](const Json& img) {
        if (const Json* v = member(img, "bufferView")) mark(viewUsedElsewhere)(*v);
    });
    forEachExtensionViewRef(j, mark(viewUsedElsewhere));
    r.views.resize(viewCount);
    for (std::size_t i = 0; i < viewCount; ++i) r.views[i] = viewUsedByThem[i] && !viewUsedElsewhere[i];
    return r;
}

namespace {

std::string nodeLabel(const Json& doc, std::size_t i) {
    const Json& node = required(doc, "nodes")[i];
    const Json* name = member(node, "name");
    return entryLabel("node", i, name && name->is_string() ? name->get<std::string>() : "");
}

// The children each node lists (checkStructure has made them indices of existing nodes).
std::vector<std::vector<std::size_t>> childLists(const Json& doc) {
    const std::size_t n = arraySize(doc, "nodes");
    std::vector<std::vector<std::size_t>> children(n);
    for (std::size_t i = 0; i < n; ++i)
        forEachIn(required(doc, "nodes")[i], "children", [&](const Json& c) {
            if (c.is_number_unsigned() && c.get<std::uint64_t>() < n)
                children[i].push_back(std::size_t(c.get<std::uint64_t>()));
        });
    return children;
}

// Each node's first parent (-1: none), and the first node given a second one (or listed twice by one).
struct Parents {
    std::vector<int> of;
    std::optional<HierarchyProblem> override;
};

Parents parentsOf(const Json& doc, const std::vector<std::vector<std::size_t>>& children) {
    Parents p;
    p.of.assign(children.size(), -1);
    for (std::size_t i = 0; i < children.size(); ++i)
        for (std::size_t c : children[i]) {
            if (c == i) continue;  // a node its own child: a cycle of one, found as cycles are
            if (p.of[c] < 0) {
                p.of[c] = int(i);
                continue;
            }
            if (p.override) continue;
            const std::string child = nodeLabel(doc, c);
            p.override = HierarchyProblem{"NODE_PARENT_OVERRIDE", "/nodes/" + std::to_string(i) + "/children",
                                          std::size_t(p.of[c]) == i
                                              ? nodeLabel(doc, i) + " lists " + child + " twice among its children"
                                              : child + " is a child of both " + nodeLabel(doc, std::size_t(p.of[c])) +
                                                    " and " + nodeLabel(doc, i) + " (a node has one parent at most)"};
        }
    return p;
}

// The nodes a walk down from the roots (nodes without a parent) reaches; those it does not sit on a
// cycle or under one.
std::vector<bool> reachedFromRoots(const std::vector<int>& parent,
                                   const std::vector<std::vector<std::size_t>>& children) {
    std::vector<bool> reached(parent.size(), false);
    std::vector<std::size_t> todo;
    for (std::size_t i = 0; i < parent.size(); ++i)
        if (parent[i] < 0) todo.push_back(i), reached[i] = true;
    while (!todo.empty()) {
        const std::size_t at = todo.back();
        todo.pop_back();
        for (std::size_t c : children[at])
            if (!reached[c] && parent[c] == int(at)) reached[c] = true, todo.push_back(c);
    }
    return reached;
}

// The cycle above node `from` (every node not reached from a root has one above it or is on one): its
// nodes in parent-to-child order, starting at the lowest-numbered. A node that is its own child is a
// cycle of one.
std::vector<std::size_t> cycleAbove(std::size_t from, const std::vector<int>& parent,
                                    const std::vector<std::vector<std::size_t>>& children) {
    auto ownChild = [&](std::size_t i) {
        return std::find(children[i].begin(), children[i].end(), i) != children[i].end();
    };
    std::vector<std::size_t> path;
    std::vector<int> seenAt(parent.size(), -1);
    std::size_t at = from;
    while (seenAt[at] < 0) {
        seenAt[at] = int(path.size());
        path.push_back(at);
        if (ownChild(at)) return {at};
        at = std::size_t(parent[at]);
    }
    std::vector<std::size_t> cycle(path.begin() + seenAt[at], path.end());
    std::reverse(cycle.begin(), cycle.end());  // the walk went child to parent
    std::rotate(cycle.begin(), std::min_element(cycle.begin(), cycle.end()), cycle.end());
    return cycle;
}

}  // namespace

std::optional<HierarchyProblem> nodeHierarchyProblem(const Json& doc) {
    const std::vector<std::vector<std::size_t>> children = childLists(doc);
    const Parents parents = parentsOf(doc, children);
    for (std::size_t i = 0; i < children.size(); ++i)
        if (std::find(children[i].begin(), children[i].end(), i) != children[i].end())
            return HierarchyProblem{"NODE_LOOP", "/nodes/" + std::to_string(i) + "/children",
                                    "the node hierarchy has a cycle (" + nodeLabel(doc, i) + " -> " +
                                        nodeLabel(doc, i) + ": the node is its own child)"};
    if (parents.override) return parents.override;
    const std::vector<bool> reached = reachedFromRoots(parents.of, children);
    const auto unreached = std::find(reached.begin(), reached.end(), false);
    if (unreached == reached.end()) return std::nullopt;
    const std::vector<std::size_t> cycle = cycleAbove(std::size_t(unreached - reached.begin()), parents.of, children);
    // A long cycle is named by its first few nodes: the line stays one a person can read.
    constexpr std::size_t kNamed = 8;
    std::string path;
    for (std::size_t k = 0; k < cycle.size() && k < kNamed; ++k) path += nodeLabel(doc, cycle[k]) + " -> ";
    if (cycle.size() > kNamed) path += "... (" + std::to_string(cycle.size()) + " nodes) -> ";
    path += nodeLabel(doc, cycle.front());
    return HierarchyProblem{"NODE_LOOP", "/nodes/" + std::to_string(cycle.front()) + "/children",
                            "the node hierarchy has a cycle (" + path + ")"};
}

std::vector<int> firstParents(const Json& doc) {
    const std::vector<std::vector<std::size_t>> children = childLists(doc);
    std::vector<int> parent = parentsOf(doc, children).of;
    for (;;) {
        const std::vector<bool> reached = reachedFromRoots(parent, children);
        const auto unreached = std::find(reached.begin(), reached.end(), false);
        if (unreached == reached.end()) return parent;
        parent[cycleAbove(std::size_t(unreached - reached.begin()), parent, children).front()] = -1;
    }
}

}  // namespace retime
