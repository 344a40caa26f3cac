#pragma once
// Where glTF JSON refers to accessors and bufferViews (internal): shared by the encoder, which
// renumbers them, and the loader, which hands tinygltf the non-animation part of a file.
#include <functional>
#include <set>
#include <vector>

#include "retime/document.hpp"

namespace retime {

using RefVisitor = std::function<void(Json& ref)>;

Json* member(Json& j, const char* key);

template <class F>
void forEachIn(Json& j, const char* key, F&& f) {
    if (Json* arr = member(j, key); arr && arr->is_array())
        for (Json& e : *arr) f(e);
}

// Every place an accessor index can stand, except animation samplers.
void forEachNonAnimationAccessorRef(Json& doc, const RefVisitor& f);
void forEachSamplerAccessorRef(Json& animation, const RefVisitor& f);
// bufferView references: accessors (and their sparse parts), images, and a "bufferView" key anywhere
// inside extension JSON (KHR_draco_mesh_compression and the like).
void forEachBufferViewRef(Json& doc, const RefVisitor& f);
void visitExtensionViews(Json& j, bool inExtension, const RefVisitor& f);

int indexOf(const Json& ref);  // -1 unless an integer

// Accessors used by the given animations' samplers and nothing else, and the bufferViews only those read.
struct AnimationOnly {
    std::vector<bool> accessors, views;
};
AnimationOnly animationOnly(Json& doc, const std::set<std::size_t>& animations);

}  // namespace retime
