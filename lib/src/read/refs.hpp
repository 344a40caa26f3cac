#pragma once
// Where glTF JSON refers to accessors and bufferViews (internal). Templates over Json and const Json:
// the loader checks the references, the encoder renumbers them, and the loader's tinygltf copy drops
// the animation-only ones, all through the same list of places.
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "retime/document.hpp"

namespace retime {

template <class J>
J* member(J& j, const char* key) {
    if (!j.is_object()) return nullptr;
    auto it = j.find(key);
    return it == j.end() ? nullptr : &*it;
}

template <class J, class F>
void forEachIn(J& j, const char* key, F&& f) {
    if (J* arr = member(j, key); arr && arr->is_array())
        for (J& e : *arr) f(e);
}

template <class J, class F>
void forEachValue(J* obj, F&& f) {
    if (obj && obj->is_object())
        for (auto& [k, v] : obj->items()) f(v);
}

// Every place an accessor index can stand, except animation samplers (the caller decides about those).
template <class J, class F>
void forEachNonAnimationAccessorRef(J& doc, F&& f) {
    forEachIn(doc, "meshes", [&](J& mesh) {
        forEachIn(mesh, "primitives", [&](J& prim) {
            forEachValue(member(prim, "attributes"), f);
            if (J* i = member(prim, "indices")) f(*i);
            forEachIn(prim, "targets", [&](J& t) { forEachValue(&t, f); });
        });
    });
    forEachIn(doc, "skins", [&](J& skin) {
        if (J* m = member(skin, "inverseBindMatrices")) f(*m);
    });
    forEachIn(doc, "nodes", [&](J& node) {
        if (J* ext = member(node, "extensions"))
            if (J* inst = member(*ext, "EXT_mesh_gpu_instancing")) forEachValue(member(*inst, "attributes"), f);
    });
}

template <class J, class F>
void forEachSamplerAccessorRef(J& animation, F&& f) {
    forEachIn(animation, "samplers", [&](J& s) {
        if (J* i = member(s, "input")) f(*i);
        if (J* o = member(s, "output")) f(*o);
    });
}

// The bufferViews one accessor reads: its own and those of its sparse parts.
template <class J, class F>
void forEachViewOfAccessor(J& accessor, F&& f) {
    if (J* v = member(accessor, "bufferView")) f(*v);
    if (J* sp = member(accessor, "sparse"))
        for (const char* part : {"indices", "values"})
            if (J* p = member(*sp, part))
                if (J* v = member(*p, "bufferView")) f(*v);
}

// A "bufferView" key anywhere inside extension JSON (KHR_draco_mesh_compression and the like).
template <class J, class F>
void forEachExtensionViewRef(J& j, F&& f, bool inExtension = false) {
    if (j.is_object()) {
        for (auto& [k, v] : j.items()) {
            if (inExtension && k == "bufferView") f(v);
            else forEachExtensionViewRef(v, f, inExtension || k == "extensions");
        }
    } else if (j.is_array()) {
        for (J& e : j) forEachExtensionViewRef(e, f, inExtension);
    }
}

// Every bufferView reference: accessors (and their sparse parts), images, extensions.
template <class J, class F>
void forEachBufferViewRef(J& doc, F&& f) {
    forEachIn(doc, "accessors", [&](J& a) { forEachViewOfAccessor(a, f); });
    forEachIn(doc, "images", [&](J& img) {
        if (J* v = member(img, "bufferView")) f(*v);
    });
    forEachExtensionViewRef(doc, f);
}

// Every buffer index: each bufferView's own and, in a bufferView's EXT_/KHR_meshopt_compression object,
// the buffer that holds its compressed bytes (the view's own buffer is then the fallback). Extension
// JSON at bufferView level holds no bufferView index, so forEachExtensionViewRef has nothing to renumber
// there; these buffer indices are the writer's to set when it lays buffers out anew.
template <class J, class F>
void forEachBufferRef(J& doc, F&& f) {
    forEachIn(doc, "bufferViews", [&](J& view) {
        if (J* b = member(view, "buffer")) f(*b);
        if (J* ext = member(view, "extensions"))
            for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"})
                if (J* m = member(*ext, name))
                    if (J* b = member(*m, "buffer")) f(*b);
    });
}

int indexOf(const Json& ref);  // -1 unless an integer

// Accessors used by the given animations' samplers and nothing else, and the bufferViews only those read.
struct AnimationOnly {
    std::vector<bool> accessors, views;
};
// `keep` lists accessors that stay although those animations read them (channels written back as stored).
AnimationOnly animationOnly(const Json& doc, const std::set<std::size_t>& animations,
                            const std::set<std::size_t>& keep = {});

// What is wrong with the node hierarchy, when glTF forbids it: a node listed as a child of two nodes (or
// twice by one), or a cycle of children. The one check every command makes at load (gltf_read.cpp), and
// the rig's (pose.cpp). `code` is the glTF-Validator's (NODE_PARENT_OVERRIDE, NODE_LOOP), `pointer` the
// node it is about, `message` names the nodes: "the node hierarchy has a cycle (node 3 'a' -> node 5 'b'
// -> node 3 'a')", each arrow from a parent to its child.
struct HierarchyProblem {
    std::string code, pointer, message;
};
std::optional<HierarchyProblem> nodeHierarchyProblem(const Json& doc);

// Per node, its parent (-1 for a root) as a player builds the tree: each node under the first node that
// lists it; a node on a cycle (and the nodes under it) under nothing but the cycle, so -1 is given to the
// lowest-numbered node of each cycle to make it a root. For a hierarchy nodeHierarchyProblem finds nothing
// wrong with, the file's own parents.
std::vector<int> firstParents(const Json& doc);

}  // namespace retime
