#include "retime/table.hpp"

#include <charconv>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "retime/error.hpp"
#include "retime/evaluate.hpp"
#include "retime/format.hpp"
#include "retime/hemisphere.hpp"
#include "retime/resample.hpp"

namespace retime {

namespace {

constexpr double kDeg = 180.0 / M_PI;

const EulerOrder kOrders[] = {EulerOrder::XYZ, EulerOrder::XZY, EulerOrder::YXZ, EulerOrder::YZX, EulerOrder::ZXY, EulerOrder::ZYX};

std::string number(double v) {
    if (v == 0.0) v = 0.0;  // no "-0"
    char b[32];
    auto [p, ec] = std::to_chars(b, b + sizeof b, v);  // shortest text that reads back the same double
    return ec == std::errc() ? std::string(b, p) : "nan";
}

// Key times are float32: the shortest text that reads back as the same float.
std::string timeText(double t) {
    char b[32];
    auto [p, ec] = std::to_chars(b, b + sizeof b, float(t));
    return ec == std::errc() ? std::string(b, p) : number(t);
}

double wrapNear(double angle, double reference) {
    return angle + 2.0 * M_PI * std::round((reference - angle) / (2.0 * M_PI));
}

bool isVector(TargetPath p) { return p == TargetPath::Translation || p == TargetPath::Scale; }

std::string csvField(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

std::vector<std::string> csvSplit(const std::string& line, std::size_t lineNo) {
    std::vector<std::string> out;
    std::string cur;
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quoted) {
            if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') cur += '"', ++i;
            else if (c == '"') quoted = false;
            else cur += c;
        } else if (c == '"') {
            quoted = true;
        } else if (c == ',') {
            out.push_back(cur), cur.clear();
        } else if (c != '\r') {
            cur += c;
        }
    }
    if (quoted) throw InputError("line " + std::to_string(lineNo) + ": a quoted field is not closed");
    out.push_back(cur);
    return out;
}

double parseNumber(const std::string& s, const std::string& where) {
    double v = 0.0;
    const char* b = s.data();
    const char* e = b + s.size();
    while (b < e && *b == ' ') ++b;
    while (e > b && e[-1] == ' ') --e;
    auto [p, ec] = std::from_chars(b, e, v);
    if (ec != std::errc() || p != e || b == e || !std::isfinite(v)) throw InputError(where + ": '" + s + "' is not a finite number");
    return v;
}

TargetPath parsePath(const std::string& s, const std::string& where) {
    if (s == "rotation") return TargetPath::Rotation;
    if (s == "translation") return TargetPath::Translation;
    if (s == "scale") return TargetPath::Scale;
    throw InputError(where + ": path '" + s + "' is not rotation, translation or scale");
}

Interpolation parseInterpolation(const std::string& s, const std::string& where) {
    if (s.empty() || s == "LINEAR") return Interpolation::Linear;
    if (s == "STEP") return Interpolation::Step;
    throw InputError(where + ": interpolation '" + s + "' is not LINEAR or STEP");
}

// The format a set of rotation columns states, when they are the columns of one.
std::optional<TableFormat> formatOfColumns(const std::vector<std::string>& cols) {
    for (Representation r : {Representation::Quaternion, Representation::AxisAngle, Representation::Matrix})
        for (bool degrees : {true, false}) {
            TableFormat f{r, EulerOrder::XYZ, degrees};
            if (rotationColumns(f) == cols) return f;
        }
    for (EulerOrder o : kOrders)
        for (bool degrees : {true, false}) {
            TableFormat f{Representation::Euler, o, degrees};
            if (rotationColumns(f) == cols) return f;
        }
    return std::nullopt;
}

Quat rotationOf(const std::vector<double>& v, const TableFormat& f, const std::string& where) {
    const double unit = f.degrees ? 1.0 / kDeg : 1.0;
    Quat q(1.0, 0.0, 0.0, 0.0);
    switch (f.representation) {
        case Representation::Quaternion: q = fromXYZW(v[0], v[1], v[2], v[3]); break;
        case Representation::Euler: q = fromEuler({v[0] * unit, v[1] * unit, v[2] * unit}, f.order); break;
        case Representation::AxisAngle:
            if (v[0] == 0 && v[1] == 0 && v[2] == 0 && v[3] != 0) throw InputError(where + ": an axis of length 0");
            q = fromAxisAngle({v[0], v[1], v[2]}, v[3] * unit);
            break;
        case Representation::Matrix: {
            glm::dmat3 m;
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) m[c][r] = v[std::size_t(3 * r + c)];
            try {
                q = fromMatrix(m);
            } catch (const std::invalid_argument& e) {
                throw InputError(where + ": " + e.what());
            }
            break;
        }
    }
    const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
    if (!(n > 1e-9)) throw InputError(where + ": not a rotation (length " + number(n) + ")");
    return q / n;
}

// The float32 quaternion whose rotation is nearest to q: round, then, when that is not within 1e-7
// degrees, look one and then two float steps around each component. A key exported from float32 comes
// back as the very floats it was (their direction is exactly the exported rotation).
void nearestFloatRotation(const Quat& q, float* out) {
    const double target[4] = {q.x, q.y, q.z, q.w};
    float base[4];
    for (int i = 0; i < 4; ++i) base[i] = float(target[i]);
    auto error = [&](const float* c) { return angleBetween(q, fromXYZW(c)); };
    std::copy(base, base + 4, out);
    double best = error(out);
    for (int reach = 1; reach <= 2 && best > 1e-7 / kDeg; ++reach) {
        const int side = 2 * reach + 1;
        int combos = 1;
        for (int i = 0; i < 4; ++i) combos *= side;
        for (int m = 0; m < combos; ++m) {
            float c[4];
            for (int i = 0, r = m; i < 4; ++i, r /= side) {
                c[i] = base[i];
                for (int step = r % side - reach; step > 0; --step) c[i] = std::nextafter(c[i], INFINITY);
                for (int step = r % side - reach; step < 0; ++step) c[i] = std::nextafter(c[i], -INFINITY);
            }
            const double e = error(c);
            if (e < best) best = e, std::copy(c, c + 4, out);
        }
    }
}

}  // namespace

std::optional<TableFormat> parseRepresentation(const std::string& text) {
    if (text == "quat") return TableFormat{Representation::Quaternion};
    if (text == "axis-angle") return TableFormat{Representation::AxisAngle};
    if (text == "matrix") return TableFormat{Representation::Matrix};
    if (text.rfind("euler:", 0) == 0)
        for (EulerOrder o : kOrders)
            if (text.substr(6) == toString(o)) return TableFormat{Representation::Euler, o};
    return std::nullopt;
}

std::string toString(const TableFormat& f) {
    switch (f.representation) {
        case Representation::Quaternion: return "quat";
        case Representation::Euler: return std::string("euler:") + toString(f.order);
        case Representation::AxisAngle: return "axis-angle";
        case Representation::Matrix: return "matrix";
    }
    return "?";
}

std::vector<std::string> rotationColumns(const TableFormat& f) {
    const std::string unit = f.degrees ? "_deg" : "_rad";
    switch (f.representation) {
        case Representation::Quaternion: return {"qx", "qy", "qz", "qw"};
        case Representation::Euler: {
            const std::string axes = toString(f.order);
            return {axes.substr(0, 1) + unit, axes.substr(1, 1) + unit, axes.substr(2, 1) + unit};
        }
        case Representation::AxisAngle: return {"ax", "ay", "az", "angle" + unit};
        case Representation::Matrix: {
            std::vector<std::string> m;
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) m.push_back("m" + std::to_string(r) + std::to_string(c));
            return m;
        }
    }
    return {};
}

namespace {

// Rows a channel gives: its keys, or its frames at the export rate (+2 for the exact ends).
double rowsOf(const Track& t, const ExportOptions& o) {
    if (!o.at || !t.keyCount()) return double(t.keyCount());
    return std::floor((t.endTime() - t.startTime()) * o.at->fps()) + 2.0;
}

[[noreturn]] void tooManyRows(double rows, const ExportOptions& o) {
    throw Error(ExitCode::Usage, "", "sampling at " + o.at->toString() + " fps would make about " + formatNumber(rows) +
                                         " rows, more than the limit of " + std::to_string(o.maxRows));
}

}  // namespace

TableChannel exportTrack(const Track& t, const ExportOptions& o) {
    const double rows = rowsOf(t, o);
    if (!(rows <= double(o.maxRows))) tooManyRows(rows, o);
    TableChannel ch;
    ch.path = t.path == TargetPath::Pointer && t.rotation ? TargetPath::Rotation : t.path;
    ch.interpolation = t.interpolation == Interpolation::Step ? Interpolation::Step : Interpolation::Linear;
    std::vector<float> times = t.times;
    if (o.at && t.keyCount()) try {
            times = frameGrid(t.startTime(), t.endTime(), *o.at);
        } catch (const std::invalid_argument& e) {  // frame numbers beyond 2^52
            throw Error(ExitCode::Usage, "", std::string("sampling at ") + o.at->toString() + " fps: " + e.what());
        }
    const bool quat = t.rotation && t.components == 4;
    const double unit = o.format.degrees ? kDeg : 1.0;
    std::vector<double> v(std::size_t(t.components));
    Quat previous(1, 0, 0, 0);
    std::array<double, 3> previousEuler{};
    for (std::size_t k = 0; k < times.size(); ++k) {
        TableRow row;
        row.time = times[k];
        evaluate(t, double(times[k]), v.data());
        if (!quat) {
            row.values.assign(v.begin(), v.begin() + std::min<std::ptrdiff_t>(3, std::ptrdiff_t(v.size())));
            ch.rows.push_back(std::move(row));
            continue;
        }
        Quat q = glm::normalize(fromXYZW(v[0], v[1], v[2], v[3]));
        switch (o.format.representation) {
            case Representation::Quaternion:
                if (k && q.x * previous.x + q.y * previous.y + q.z * previous.z + q.w * previous.w < 0) q = -q;
                row.values = {q.x, q.y, q.z, q.w};
                break;
            case Representation::Euler: {
                const Euler e = toEuler(q, o.format.order);
                row.gimbal = std::abs(std::abs(e.angles[1]) * kDeg - 90.0) <= o.gimbalThresholdDegrees;
                std::array<double, 3> a = e.angles;
                if (k) {
                    // the other triple of the same rotation: (a0 + pi, pi - a1, a2 + pi)
                    std::array<double, 3> b = {a[0] + M_PI, M_PI - a[1], a[2] + M_PI};
                    double da = 0, db = 0;
                    for (int i = 0; i < 3; ++i) {
                        a[std::size_t(i)] = wrapNear(a[std::size_t(i)], previousEuler[std::size_t(i)]);
                        b[std::size_t(i)] = wrapNear(b[std::size_t(i)], previousEuler[std::size_t(i)]);
                        da += std::abs(a[std::size_t(i)] - previousEuler[std::size_t(i)]);
                        db += std::abs(b[std::size_t(i)] - previousEuler[std::size_t(i)]);
                    }
                    if (db < da - 1e-12 && angleBetween(fromEuler(b, o.format.order), q) < 1e-9) a = b;
                }
                previousEuler = a;
                row.values = {a[0] * unit, a[1] * unit, a[2] * unit};
                break;
            }
            case Representation::AxisAngle: {
                const AxisAngle aa = toAxisAngle(q);
                row.values = {aa.axis.x, aa.axis.y, aa.axis.z, aa.angle * unit};
                break;
            }
            case Representation::Matrix: {
                const glm::dmat3 m = toMatrix3(q);
                for (int r = 0; r < 3; ++r)
                    for (int c = 0; c < 3; ++c) row.values.push_back(m[c][r]);
                break;
            }
        }
        previous = q;
        ch.rows.push_back(std::move(row));
    }
    return ch;
}

std::string writeCsv(const Table& table) {
    bool rotations = false, vectors = false;
    for (const TableChannel& c : table.channels) rotations |= c.path == TargetPath::Rotation, vectors |= isVector(c.path);
    const std::vector<std::string> rot = rotations ? rotationColumns(table.format) : std::vector<std::string>{};
    const bool gimbal = rotations && table.format.representation == Representation::Euler;
    std::string out = "time,animation,node,path,interpolation";
    for (const std::string& c : rot) out += "," + c;
    if (vectors) out += ",x,y,z";
    if (gimbal) out += ",gimbal";
    out += "\n";
    for (const TableChannel& c : table.channels)
        for (const TableRow& r : c.rows) {
            out += timeText(r.time) + "," + csvField(c.animation) + "," + csvField(c.node) + "," + toString(c.path) + "," + toString(c.interpolation);
            const bool isRot = c.path == TargetPath::Rotation;
            for (std::size_t i = 0; i < rot.size(); ++i) out += "," + (isRot ? number(r.values[i]) : std::string());
            if (vectors)
                for (std::size_t i = 0; i < 3; ++i) out += "," + (!isRot ? number(r.values[i]) : std::string());
            if (gimbal) out += isRot ? (r.gimbal ? ",1" : ",0") : ",";
            out += "\n";
        }
    return out;
}

std::string writeJson(const Table& table) {
    Json channels = Json::array();
    for (const TableChannel& c : table.channels) {
        Json times = Json::array(), values = Json::array(), gimbal = Json::array();
        for (const TableRow& r : c.rows) times.push_back(r.time), values.push_back(r.values), gimbal.push_back(r.gimbal);
        Json ch = {{"animation", c.animation}, {"node", c.node}, {"path", toString(c.path)}, {"interpolation", toString(c.interpolation)},
                   {"columns", c.path == TargetPath::Rotation ? rotationColumns(table.format) : std::vector<std::string>{"x", "y", "z"}},
                   {"times", times}, {"values", values}};
        if (c.path == TargetPath::Rotation && table.format.representation == Representation::Euler) ch["gimbal"] = gimbal;
        channels.push_back(std::move(ch));
    }
    return Json{{"format", toString(table.format)}, {"units", table.format.degrees ? "degrees" : "radians"}, {"channels", channels}}.dump(1) + "\n";
}

Table readTable(const std::string& text, bool json) {
    Table t;
    if (json) {
        Json j;
        try {
            j = Json::parse(text);
        } catch (const Json::exception& e) {
            throw InputError(std::string("malformed JSON: ") + e.what());
        }
        try {
            auto f = parseRepresentation(j.at("format").get<std::string>());
            if (!f) throw InputError("/format: '" + j["format"].get<std::string>() + "' is not quat, euler:ORDER, axis-angle or matrix");
            t.format = *f;
            t.format.degrees = j.value("units", std::string("degrees")) != "radians";
            const Json& chans = j.at("channels");
            for (std::size_t i = 0; i < chans.size(); ++i) {
                const std::string where = "/channels/" + std::to_string(i);
                const Json& c = chans[i];
                TableChannel ch;
                ch.animation = c.contains("animation") ? (c["animation"].is_string() ? c["animation"].get<std::string>() : c["animation"].dump()) : "0";
                ch.node = c.at("node").is_string() ? c["node"].get<std::string>() : c["node"].dump();
                ch.path = parsePath(c.at("path").get<std::string>(), where);
                ch.interpolation = parseInterpolation(c.value("interpolation", std::string("LINEAR")), where);
                const std::size_t width = ch.path == TargetPath::Rotation ? rotationColumns(t.format).size() : 3;
                const Json& times = c.at("times");
                const Json& values = c.at("values");
                if (times.size() != values.size()) throw InputError(where + ": " + std::to_string(times.size()) + " times but " + std::to_string(values.size()) + " values");
                for (std::size_t k = 0; k < times.size(); ++k) {
                    TableRow r;
                    r.time = times[k].get<double>();
                    if (!values[k].is_array() || values[k].size() != width)
                        throw InputError(where + "/values/" + std::to_string(k) + ": expected " + std::to_string(width) + " numbers");
                    for (const Json& v : values[k]) r.values.push_back(v.get<double>());
                    ch.rows.push_back(std::move(r));
                }
                t.channels.push_back(std::move(ch));
            }
        } catch (const Json::exception& e) {
            throw InputError(std::string("malformed table: ") + e.what());
        }
        return t;
    }
    std::istringstream in(text);
    std::string line;
    std::size_t lineNo = 0;
    std::vector<std::string> header;
    while (header.empty() && std::getline(in, line)) {
        ++lineNo;
        if (line.find_first_not_of(" \r") != std::string::npos) header = csvSplit(line, lineNo);
    }
    if (header.empty()) throw InputError("the table is empty");
    std::map<std::string, std::size_t> col;
    for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
    for (const char* required : {"time", "node", "path"})
        if (!col.count(required)) throw InputError("line 1: no '" + std::string(required) + "' column");
    // The rotation columns are what is left between the known ones: they must name one format.
    std::vector<std::string> rot;
    for (const std::string& h : header)
        if (h != "time" && h != "animation" && h != "node" && h != "path" && h != "interpolation" && h != "x" && h != "y" && h != "z" && h != "gimbal")
            rot.push_back(h);
    if (!rot.empty()) {
        auto f = formatOfColumns(rot);
        if (!f) {
            std::string list;
            for (const std::string& r : rot) list += (list.empty() ? "" : ",") + r;
            throw InputError("line 1: columns " + list + " are not those of quat, euler:ORDER (X_deg,Y_deg,Z_deg), axis-angle or matrix");
        }
        t.format = *f;
    }
    const bool hasXYZ = col.count("x") && col.count("y") && col.count("z");
    while (std::getline(in, line)) {
        ++lineNo;
        if (line.find_first_not_of(" \r") == std::string::npos) continue;
        const std::string where = "line " + std::to_string(lineNo);
        const std::vector<std::string> f = csvSplit(line, lineNo);
        if (f.size() != header.size())
            throw InputError(where + ": " + std::to_string(f.size()) + " fields, the header has " + std::to_string(header.size()));
        const std::string anim = col.count("animation") ? f[col["animation"]] : "0";
        const std::string node = f[col["node"]];
        const TargetPath path = parsePath(f[col["path"]], where);
        const Interpolation interp = parseInterpolation(col.count("interpolation") ? f[col["interpolation"]] : "", where);
        if (t.channels.empty() || t.channels.back().animation != anim || t.channels.back().node != node || t.channels.back().path != path) {
            TableChannel ch;
            ch.animation = anim, ch.node = node, ch.path = path, ch.interpolation = interp;
            t.channels.push_back(std::move(ch));
        }
        TableChannel& ch = t.channels.back();
        if (ch.interpolation != interp) throw InputError(where + ": the interpolation changes inside a channel");
        TableRow r;
        r.time = parseNumber(f[col["time"]], where + " time");
        if (!ch.rows.empty() && !(r.time > ch.rows.back().time)) throw InputError(where + ": time " + f[col["time"]] + " does not increase");
        if (path == TargetPath::Rotation) {
            if (rot.empty()) throw InputError(where + ": a rotation row, but the header has no rotation columns");
            for (const std::string& c : rot) r.values.push_back(parseNumber(f[col[c]], where + " " + c));
        } else {
            if (!hasXYZ) throw InputError(where + ": a " + std::string(toString(path)) + " row, but the header has no x,y,z columns");
            for (const char* c : {"x", "y", "z"}) r.values.push_back(parseNumber(f[col[c]], where + " " + c));
        }
        ch.rows.push_back(std::move(r));
    }
    return t;
}

Track importChannel(const TableChannel& ch, const TableFormat& format, const Track& kind) {
    Track t;
    t.node = kind.node, t.path = kind.path, t.pointer = kind.pointer, t.rotation = kind.rotation;
    t.components = kind.components, t.sourceSampler = kind.sourceSampler;
    t.interpolation = ch.interpolation;
    const std::string where = "channel " + ch.animation + "/" + ch.node + "/" + toString(ch.path);
    for (std::size_t k = 0; k < ch.rows.size(); ++k) {
        const TableRow& r = ch.rows[k];
        const float time = float(r.time);
        if (!(time >= 0)) throw InputError(where + " row " + std::to_string(k + 1) + ": negative time");
        if (!t.times.empty() && !(time > t.times.back()))
            throw InputError(where + " row " + std::to_string(k + 1) + ": times closer than float32 can tell apart");
        t.times.push_back(time);
        if (t.rotation) {
            float q[4];
            nearestFloatRotation(rotationOf(r.values, format, where + " row " + std::to_string(k + 1)), q);
            t.values.insert(t.values.end(), q, q + 4);
        } else {
            for (double v : r.values) t.values.push_back(float(v));
        }
    }
    if (t.times.empty()) throw InputError(where + ": no rows");
    alignHemispheres(t);
    return t;
}

}  // namespace retime

#include "retime/decode.hpp"
#include "retime/encode.hpp"

namespace retime {

namespace {

// The label a table uses: the name when it is there and unique, else the index.
std::vector<std::string> labels(const std::vector<std::string>& names) {
    std::vector<std::string> out(names.size());
    for (std::size_t i = 0; i < names.size(); ++i) {
        const bool unique = !names[i].empty() && std::count(names.begin(), names.end(), names[i]) == 1;
        out[i] = unique ? names[i] : std::to_string(i);
    }
    return out;
}

std::vector<std::string> nodeNames(const Document& doc) {
    std::vector<std::string> n;
    if (doc.json.contains("nodes"))
        for (const Json& node : doc.json["nodes"]) n.push_back(node.value("name", std::string()));
    return n;
}

std::vector<std::string> animationNames(const Document& doc) {
    std::vector<std::string> n;
    for (std::size_t a = 0; a < animationCount(doc); ++a) n.push_back(animationName(doc, a));
    return n;
}

// The index a label (name or number) stands for, or -1.
int resolve(const std::string& label, const std::vector<std::string>& names) {
    for (std::size_t i = 0; i < names.size(); ++i)
        if (names[i] == label) return int(i);
    std::size_t index = 0;
    auto [p, ec] = std::from_chars(label.data(), label.data() + label.size(), index);
    if (ec == std::errc() && p == label.data() + label.size() && index < names.size()) return int(index);
    return -1;
}

std::string listOf(const std::vector<std::string>& labels) {
    std::string s;
    for (std::size_t i = 0; i < labels.size() && i < 20; ++i) s += (i ? ", " : "") + labels[i];
    return labels.size() > 20 ? s + ", ..." : s.empty() ? "none" : s;
}

TargetPath tablePath(const Track& t) { return t.path == TargetPath::Pointer && t.rotation ? TargetPath::Rotation : t.path; }

}  // namespace

Table exportTable(const Document& doc, const TableSelection& sel, const ExportOptions& options) {
    Table table;
    table.format = options.format;
    const std::vector<std::string> anims = animationNames(doc), animLabels = labels(anims);
    const std::vector<std::string> nodes = nodeNames(doc), nodeLabels = labels(nodes);
    std::vector<std::size_t> chosenAnims;
    if (sel.animation) {
        const int a = resolve(*sel.animation, anims);
        if (a < 0) throw Error(ExitCode::Usage, "", "no animation '" + *sel.animation + "' (the file has " + listOf(animLabels) + ")");
        chosenAnims.push_back(std::size_t(a));
    } else {
        for (std::size_t a = 0; a < anims.size(); ++a) chosenAnims.push_back(a);
    }
    std::vector<int> chosenNodes;
    for (const std::string& n : sel.nodes) {
        const int i = resolve(n, nodes);
        if (i < 0) throw Error(ExitCode::Usage, "", "no node '" + n + "' (the file has " + listOf(nodeLabels) + ")");
        chosenNodes.push_back(i);
    }
    double total = 0.0;
    for (std::size_t a : chosenAnims)
        for (std::size_t c = 0; c < channelCount(doc, a); ++c) {
            const Track t = decodeChannel(doc, a, c);
            const TargetPath path = tablePath(t);
            if (std::find(sel.paths.begin(), sel.paths.end(), path) == sel.paths.end()) continue;
            if (path == TargetPath::Rotation && !t.rotation) continue;
            if (!chosenNodes.empty() && std::find(chosenNodes.begin(), chosenNodes.end(), t.node) == chosenNodes.end()) continue;
            if (t.node < 0) continue;
            total += rowsOf(t, options);
            if (!(total <= double(options.maxRows))) tooManyRows(total, options);
            TableChannel ch = exportTrack(t, options);
            ch.animation = animLabels[a];
            ch.node = nodeLabels[std::size_t(t.node)];
            table.channels.push_back(std::move(ch));
        }
    return table;
}

void applyTable(Document& doc, const Table& table) {
    const std::vector<std::string> anims = animationNames(doc), nodes = nodeNames(doc);
    std::map<std::size_t, Clip> clips;
    std::map<std::pair<std::size_t, std::size_t>, bool> replaced;
    for (const TableChannel& ch : table.channels) {
        const int a = resolve(ch.animation, anims);
        if (a < 0) throw InputError("the table names animation '" + ch.animation + "', which the file does not have (it has " + listOf(labels(anims)) + ")");
        const int n = resolve(ch.node, nodes);
        if (n < 0) throw InputError("the table names node '" + ch.node + "', which the file does not have");
        Clip& clip = clips[std::size_t(a)];
        if (clip.tracks.empty()) {
            clip.sourceIndex = a;
            clip.name = anims[std::size_t(a)];
            for (std::size_t c = 0; c < channelCount(doc, std::size_t(a)); ++c) {
                Track t = decodeChannel(doc, std::size_t(a), c);
                t.keepSource = true;
                clip.tracks.push_back(std::move(t));
            }
        }
        bool found = false;
        for (std::size_t c = 0; c < clip.tracks.size(); ++c) {
            Track& t = clip.tracks[c];
            if (t.node != n || tablePath(t) != ch.path || (ch.path == TargetPath::Rotation && !t.rotation)) continue;
            if (replaced[{std::size_t(a), c}]) throw InputError("the table holds channel " + ch.animation + "/" + ch.node + "/" + toString(ch.path) + " twice");
            t = importChannel(ch, table.format, t);
            replaced[{std::size_t(a), c}] = true;
            found = true;
            break;
        }
        if (!found)
            throw InputError("animation '" + ch.animation + "' has no " + std::string(toString(ch.path)) + " channel for node '" + ch.node + "'");
    }
    std::vector<Clip> list;
    for (auto& [a, c] : clips) list.push_back(std::move(c));
    encodeAnimations(doc, list);
}

}  // namespace retime
