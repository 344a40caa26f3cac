#include "read/json_check.hpp"

#include <cmath>
#include <functional>
#include <string>

#include "retime/error.hpp"

namespace retime {

std::size_t arraySize(const Json& root, const char* key) {
    auto it = root.find(key);
    return it != root.end() && it->is_array() ? it->size() : 0;
}

const Json& required(const Json& object, const std::string& key) {
    if (!object.is_object())
        throw InputError("malformed glTF: expected an object holding \"" + key + "\", got " + jsonTypeName(object));
    auto it = object.find(key);
    if (it == object.end()) throw InputError("malformed glTF: the member \"" + key + "\" is missing");
    return *it;
}

const char* jsonTypeName(const Json& j) {
    switch (j.type()) {
        case Json::value_t::null: return "null";
        case Json::value_t::object: return "an object";
        case Json::value_t::array: return "an array";
        case Json::value_t::string: return "a string";
        case Json::value_t::boolean: return "a boolean";
        case Json::value_t::number_integer: return j.get<std::int64_t>() < 0 ? "a negative number" : "an integer";
        case Json::value_t::number_unsigned: return "an integer";
        case Json::value_t::number_float: return "a fractional number";
        default: return "an unsupported value";
    }
}

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw InputError(path + ": " + what); }

[[noreturn]] void wrongType(const std::string& path, const char* expected, const Json& got) {
    fail(path, std::string("expected ") + expected + ", got " + jsonTypeName(got));
}

// A number the spec wants as an integer may be written with a fraction part of zero ("byteLength":
// 4.0; the validator accepts it). Such a value becomes the integer it is, in place, so every later
// `get<std::size_t>()` reads it exactly and the written file carries it as an integer; a float with a
// fraction, or beyond 2^53 where doubles stop being exact, stays what it is and fails the check.
void integral(Json& v) {
    if (!v.is_number_float()) return;
    const double d = v.get<double>();
    if (std::isfinite(d) && d >= 0 && d <= 9007199254740992.0 && std::floor(d) == d) v = std::uint64_t(d);
}

struct Checker {
    Json& root;

    void object(const Json& j, const std::string& path) {
        if (!j.is_object()) wrongType(path, "an object", j);
    }

    // Non-const: the integer checks below normalize what they look at (integral()).
    Json* find(const Json& obj, const char* key) {
        Json& o = const_cast<Json&>(obj);
        auto it = o.find(key);
        return it == o.end() ? nullptr : &*it;
    }

    // An array (optional unless `required`) whose elements are checked by `each`.
    void array(const Json& obj, const char* key, const std::string& path,
               const std::function<void(const Json&, const std::string&)>& each = {}, bool required = false) {
        const Json* a = find(obj, key);
        if (!a) {
            if (required) fail(path, std::string("has no ") + key);
            return;
        }
        const std::string p = path + "/" + key;
        if (!a->is_array()) wrongType(p, "an array", *a);
        if (each)
            for (std::size_t i = 0; i < a->size(); ++i) each((*a)[i], p + "/" + std::to_string(i));
    }

    void uint(const Json& obj, const char* key, const std::string& path, bool required = false) {
        Json* v = find(obj, key);
        if (!v) {
            if (required) fail(path, std::string("has no ") + key);
            return;
        }
        integral(*v);
        if (!v->is_number_unsigned()) wrongType(path + "/" + key, "a non-negative integer", *v);
    }

    void indexValue(const Json& cv, const std::string& path, const char* target) {
        Json& v = const_cast<Json&>(cv);
        integral(v);
        if (!v.is_number_unsigned()) wrongType(path, "an index (a non-negative integer)", v);
        const std::size_t limit = arraySize(root, target);
        if (v.get<std::uint64_t>() >= limit)
            fail(path,
                 std::string("refers to ") + target + "[" + v.dump() + "], but the file has " + std::to_string(limit));
    }

    void index(const Json& obj, const char* key, const std::string& path, const char* target, bool required = false) {
        const Json* v = find(obj, key);
        if (!v) {
            if (required) fail(path, std::string("has no ") + key);
            return;
        }
        indexValue(*v, path + "/" + key, target);
    }

    void string(const Json& obj, const char* key, const std::string& path, bool required = false) {
        const Json* v = find(obj, key);
        if (!v) {
            if (required) fail(path, std::string("has no ") + key);
            return;
        }
        if (!v->is_string()) wrongType(path + "/" + key, "a string", *v);
    }

    void boolean(const Json& obj, const char* key, const std::string& path) {
        if (const Json* v = find(obj, key); v && !v->is_boolean()) wrongType(path + "/" + key, "a boolean", *v);
    }

    void objectMember(const Json& obj, const char* key, const std::string& path) {
        if (const Json* v = find(obj, key); v) object(*v, path + "/" + key);
    }

    void numbers(const Json& obj, const char* key, const std::string& path, std::size_t size = 0) {
        const Json* v = find(obj, key);
        if (!v) return;
        const std::string p = path + "/" + key;
        if (!v->is_array()) wrongType(p, "an array of numbers", *v);
        if (size && v->size() != size)
            fail(p, "expected " + std::to_string(size) + " numbers, got " + std::to_string(v->size()));
        for (std::size_t i = 0; i < v->size(); ++i)
            if (!(*v)[i].is_number()) wrongType(p + "/" + std::to_string(i), "a number", (*v)[i]);
    }

    // An object whose values are all indices into `target` (mesh attributes, morph targets).
    void indexMap(const Json& obj, const char* key, const std::string& path, const char* target,
                  bool required = false) {
        const Json* m = find(obj, key);
        if (!m) {
            if (required) fail(path, std::string("has no ") + key);
            return;
        }
        const std::string p = path + "/" + key;
        object(*m, p);
        for (auto& [k, v] : m->items()) indexValue(v, p + "/" + k, target);
    }

    void run() {
        object(root, "");
        array(root, "extensionsUsed", "", [&](const Json& e, const std::string& p) {
            if (!e.is_string()) wrongType(p, "a string", e);
        });
        array(root, "extensionsRequired", "", [&](const Json& e, const std::string& p) {
            if (!e.is_string()) wrongType(p, "a string", e);
        });
        array(root, "buffers", "", [&](const Json& b, const std::string& p) {
            object(b, p);
            string(b, "uri", p);
            uint(b, "byteLength", p, true);
            objectMember(b, "extensions", p);
            if (const Json* ext = find(b, "extensions"))
                for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"})
                    if (const Json* m = find(*ext, name)) {
                        object(*m, p + "/extensions/" + name);
                        boolean(*m, "fallback", p + "/extensions/" + name);
                    }
        });
        array(root, "bufferViews", "", [&](const Json& v, const std::string& p) {
            object(v, p);
            index(v, "buffer", p, "buffers", true);
            uint(v, "byteOffset", p);
            uint(v, "byteLength", p, true);
            uint(v, "byteStride", p);
            objectMember(v, "extensions", p);
            if (const Json* ext = find(v, "extensions"))
                for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"})
                    if (const Json* m = find(*ext, name)) {
                        const std::string mp = p + "/extensions/" + name;
                        object(*m, mp);
                        index(*m, "buffer", mp, "buffers", true);
                        uint(*m, "byteOffset", mp);
                        uint(*m, "byteLength", mp, true);
                        uint(*m, "byteStride", mp, true);
                        uint(*m, "count", mp, true);
                        string(*m, "mode", mp, true);
                        string(*m, "filter", mp);
                    }
        });
        array(root, "accessors", "", [&](const Json& a, const std::string& p) {
            object(a, p);
            index(a, "bufferView", p, "bufferViews");
            uint(a, "byteOffset", p);
            uint(a, "componentType", p, true);
            boolean(a, "normalized", p);
            uint(a, "count", p, true);
            string(a, "type", p, true);
            numbers(a, "min", p);
            numbers(a, "max", p);
            if (const Json* sp = find(a, "sparse")) {
                const std::string s = p + "/sparse";
                object(*sp, s);
                uint(*sp, "count", s, true);
                for (const char* part : {"indices", "values"}) {
                    const Json* q = find(*sp, part);
                    if (!q) fail(s, std::string("has no ") + part);
                    object(*q, s + "/" + part);
                    index(*q, "bufferView", s + "/" + part, "bufferViews", true);
                    uint(*q, "byteOffset", s + "/" + part);
                }
                uint(required(*sp, "indices"), "componentType", s + "/indices", true);
            }
        });
        array(root, "images", "", [&](const Json& img, const std::string& p) {
            object(img, p);
            string(img, "uri", p);
            string(img, "mimeType", p);
            index(img, "bufferView", p, "bufferViews");
        });
        array(root, "meshes", "", [&](const Json& m, const std::string& p) {
            object(m, p);
            numbers(m, "weights", p);
            array(
                m, "primitives", p,
                [&](const Json& prim, const std::string& pp) {
                    object(prim, pp);
                    indexMap(prim, "attributes", pp, "accessors", true);
                    index(prim, "indices", pp, "accessors");
                    array(prim, "targets", pp, [&](const Json& t, const std::string& tp) {
                        object(t, tp);
                        for (auto& [k, v] : t.items()) indexValue(v, tp + "/" + k, "accessors");
                    });
                    objectMember(prim, "extensions", pp);
                    if (const Json* ext = find(prim, "extensions"))
                        if (const Json* draco = find(*ext, "KHR_draco_mesh_compression")) {
                            const std::string dp = pp + "/extensions/KHR_draco_mesh_compression";
                            object(*draco, dp);
                            index(*draco, "bufferView", dp, "bufferViews", true);
                            const Json* ids = find(*draco, "attributes");
                            if (!ids) fail(dp, "has no attributes");
                            object(*ids, dp + "/attributes");
                            for (auto& [k, v] : ids->items())
                                if (integral(const_cast<Json&>(v)); !v.is_number_unsigned())
                                    wrongType(dp + "/attributes/" + k, "a Draco attribute id", v);
                        }
                },
                true);
        });
        array(root, "nodes", "", [&](const Json& n, const std::string& p) {
            object(n, p);
            string(n, "name", p);
            array(n, "children", p, [&](const Json& c, const std::string& cp) { indexValue(c, cp, "nodes"); });
            index(n, "mesh", p, "meshes");
            index(n, "skin", p, "skins");
            numbers(n, "translation", p, 3);
            numbers(n, "rotation", p, 4);
            numbers(n, "scale", p, 3);
            numbers(n, "matrix", p, 16);
            numbers(n, "weights", p);
            objectMember(n, "extensions", p);
        });
        array(root, "skins", "", [&](const Json& s, const std::string& p) {
            object(s, p);
            string(s, "name", p);
            index(s, "inverseBindMatrices", p, "accessors");
            index(s, "skeleton", p, "nodes");
            if (!find(s, "joints")) fail(p, "has no joints");
            array(s, "joints", p, [&](const Json& j, const std::string& jp) { indexValue(j, jp, "nodes"); });
        });
        array(root, "scenes", "", [&](const Json& s, const std::string& p) {
            object(s, p);
            array(s, "nodes", p, [&](const Json& n, const std::string& np) { indexValue(n, np, "nodes"); });
        });
        index(root, "scene", "", "scenes");
        array(root, "animations", "", [&](const Json& a, const std::string& p) { animation(a, p); });
    }

    void animation(const Json& a, const std::string& p) {
        object(a, p);
        string(a, "name", p);
        if (!find(a, "channels")) fail(p, "has no channels");
        if (!find(a, "samplers")) fail(p, "has no samplers");
        array(a, "samplers", p, [&](const Json& s, const std::string& sp) {
            object(s, sp);
            index(s, "input", sp, "accessors", true);
            index(s, "output", sp, "accessors", true);
            string(s, "interpolation", sp);
        });
        const std::size_t samplers = required(a, "samplers").size();
        array(a, "channels", p, [&](const Json& c, const std::string& cp) {
            object(c, cp);
            Json* s = find(c, "sampler");
            if (!s) fail(cp, "has no sampler");
            integral(*s);
            if (!s->is_number_unsigned()) wrongType(cp + "/sampler", "an index (a non-negative integer)", *s);
            if (s->get<std::uint64_t>() >= samplers)
                fail(cp + "/sampler",
                     "refers to sampler " + s->dump() + ", but the animation has " + std::to_string(samplers));
            const Json* t = find(c, "target");
            if (!t) fail(cp, "has no target");
            const std::string tp = cp + "/target";
            object(*t, tp);
            index(*t, "node", tp, "nodes");
            string(*t, "path", tp, true);
            objectMember(*t, "extensions", tp);
            if (const Json* ext = find(*t, "extensions"))
                if (const Json* ptr = find(*ext, "KHR_animation_pointer")) {
                    object(*ptr, tp + "/extensions/KHR_animation_pointer");
                    string(*ptr, "pointer", tp + "/extensions/KHR_animation_pointer", true);
                }
        });
    }
};

}  // namespace

void checkStructure(Json& gltf) { Checker{gltf}.run(); }

}  // namespace retime
