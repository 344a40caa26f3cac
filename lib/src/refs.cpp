#include "refs.hpp"

namespace retime {

Json* member(Json& j, const char* key) {
    if (!j.is_object()) return nullptr;
    auto it = j.find(key);
    return it == j.end() ? nullptr : &*it;
}

static void visitValues(Json* obj, const RefVisitor& f) {
    if (obj && obj->is_object())
        for (auto& [k, v] : obj->items()) f(v);
}

// Every place an accessor index can stand, except animation samplers (the caller decides about those).
void forEachNonAnimationAccessorRef(Json& doc, const RefVisitor& f) {
    forEachIn(doc, "meshes", [&](Json& mesh) {
        forEachIn(mesh, "primitives", [&](Json& prim) {
            visitValues(member(prim, "attributes"), f);
            if (Json* i = member(prim, "indices")) f(*i);
            forEachIn(prim, "targets", [&](Json& t) { visitValues(&t, f); });
        });
    });
    forEachIn(doc, "skins", [&](Json& skin) {
        if (Json* m = member(skin, "inverseBindMatrices")) f(*m);
    });
    forEachIn(doc, "nodes", [&](Json& node) {
        if (Json* ext = member(node, "extensions"))
            if (Json* inst = member(*ext, "EXT_mesh_gpu_instancing")) visitValues(member(*inst, "attributes"), f);
    });
}

void forEachSamplerAccessorRef(Json& anim, const RefVisitor& f) {
    forEachIn(anim, "samplers", [&](Json& s) {
        if (Json* i = member(s, "input")) f(*i);
        if (Json* o = member(s, "output")) f(*o);
    });
}

// bufferView references: accessors (and their sparse parts), images, and a "bufferView" key anywhere
// inside extension JSON (KHR_draco_mesh_compression and the like).
void visitExtensionViews(Json& j, bool inExtension, const RefVisitor& f) {
    if (j.is_object()) {
        for (auto& [k, v] : j.items()) {
            if (inExtension && k == "bufferView" && v.is_number_integer()) f(v);
            else visitExtensionViews(v, inExtension || k == "extensions", f);
        }
    } else if (j.is_array()) {
        for (Json& e : j) visitExtensionViews(e, inExtension, f);
    }
}

void forEachBufferViewRef(Json& doc, const RefVisitor& f) {
    forEachIn(doc, "accessors", [&](Json& a) {
        if (Json* v = member(a, "bufferView")) f(*v);
        if (Json* sp = member(a, "sparse")) {
            if (Json* i = member(*sp, "indices"); i && member(*i, "bufferView")) f((*i)["bufferView"]);
            if (Json* v = member(*sp, "values"); v && member(*v, "bufferView")) f((*v)["bufferView"]);
        }
    });
    forEachIn(doc, "images", [&](Json& img) {
        if (Json* v = member(img, "bufferView")) f(*v);
    });
    visitExtensionViews(doc, false, f);
}

int indexOf(const Json& ref) { return ref.is_number_integer() ? ref.get<int>() : -1; }

AnimationOnly animationOnly(Json& j, const std::set<std::size_t>& animations) {
    const std::size_t accessorCount = j.contains("accessors") ? j["accessors"].size() : 0;
    const std::size_t viewCount = j.contains("bufferViews") ? j["bufferViews"].size() : 0;
    auto mark = [](std::vector<bool>& v) {
        return [&v](Json& ref) {
            int i = indexOf(ref);
            if (i >= 0 && std::size_t(i) < v.size()) v[std::size_t(i)] = true;
        };
    };
    std::vector<bool> usedElsewhere(accessorCount, false), usedByThem(accessorCount, false);
    forEachNonAnimationAccessorRef(j, mark(usedElsewhere));
    if (j.contains("animations"))
        for (std::size_t a = 0; a < j["animations"].size(); ++a)
            forEachSamplerAccessorRef(j["animations"][a], mark(animations.count(a) ? usedByThem : usedElsewhere));
    AnimationOnly r;
    r.accessors.resize(accessorCount);
    for (std::size_t i = 0; i < accessorCount; ++i) r.accessors[i] = usedByThem[i] && !usedElsewhere[i];

    // bufferViews that only those accessors read (views unused to begin with are not theirs).
    std::vector<bool> viewUsedByThem(viewCount, false), viewUsedElsewhere(viewCount, false);
    std::size_t ai = 0;
    forEachIn(j, "accessors", [&](Json& a) {
        auto markView = mark(r.accessors[ai++] ? viewUsedByThem : viewUsedElsewhere);
        if (Json* v = member(a, "bufferView")) markView(*v);
        if (Json* sp = member(a, "sparse")) {
            if (Json* i = member(*sp, "indices"); i && member(*i, "bufferView")) markView((*i)["bufferView"]);
            if (Json* v = member(*sp, "values"); v && member(*v, "bufferView")) markView((*v)["bufferView"]);
        }
    });
    forEachIn(j, "images", [&](Json& img) {
        if (Json* v = member(img, "bufferView")) mark(viewUsedElsewhere)(*v);
    });
    visitExtensionViews(j, false, mark(viewUsedElsewhere));
    r.views.resize(viewCount);
    for (std::size_t i = 0; i < viewCount; ++i) r.views[i] = viewUsedByThem[i] && !viewUsedElsewhere[i];
    return r;
}

}  // namespace retime
