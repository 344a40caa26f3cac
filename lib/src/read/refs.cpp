#include "read/refs.hpp"

#include "read/json_check.hpp"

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
            forEachSamplerAccessorRef(required(j, "animations")[a], mark(animations.count(a) ? usedByThem : usedElsewhere));
    AnimationOnly r;
    r.accessors.resize(accessorCount);
    for (std::size_t i = 0; i < accessorCount; ++i) r.accessors[i] = usedByThem[i] && !usedElsewhere[i] && !keep.count(i);

    // bufferViews that only those accessors read (views unused to begin with are not theirs).
    std::vector<bool> viewUsedByThem(viewCount, false), viewUsedElsewhere(viewCount, false);
    std::size_t ai = 0;
    forEachIn(j, "accessors", [&](const Json& a) { forEachViewOfAccessor(a, mark(r.accessors[ai++] ? viewUsedByThem : viewUsedElsewhere)); });
    forEachIn(j, "images", [&](const Json& img) {
        if (const Json* v = member(img, "bufferView")) mark(viewUsedElsewhere)(*v);
    });
    forEachExtensionViewRef(j, mark(viewUsedElsewhere));
    r.views.resize(viewCount);
    for (std::size_t i = 0; i < viewCount; ++i) r.views[i] = viewUsedByThem[i] && !viewUsedElsewhere[i];
    return r;
}

}  // namespace retime
