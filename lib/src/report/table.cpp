#include "retime/table.hpp"

#include <charconv>
#include <functional>
#include <ostream>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string_view>

#include "retime/error.hpp"
#include "retime/impl/evaluate.hpp"
#include "retime/format.hpp"
#include "core/euler_unwrap.hpp"
#include "read/json_check.hpp"
#include "retime/impl/hemisphere.hpp"
#include "retime/impl/resample.hpp"
#include "core/lookup.hpp"
#include "retime/pipeline.hpp"

namespace retime {

namespace {

constexpr double kDeg = 180.0 / M_PI;

const EulerOrder kOrders[] = {EulerOrder::XYZ, EulerOrder::XZY, EulerOrder::YXZ,
                              EulerOrder::YZX, EulerOrder::ZXY, EulerOrder::ZYX};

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

bool isVector(TargetPath p) { return p == TargetPath::Translation || p == TargetPath::Scale; }

// A name cell a spreadsheet would take for a formula when the table is opened in one (CWE-1236): it
// starts with = + - @, or with a TAB or CR that some strip before looking for those.
bool startsFormula(std::string_view s) {
    return !s.empty() && std::string_view("=+-@\t\r").find(s[0]) != std::string_view::npos;
}

// A cell that is the guard apostrophe put before such a name: "'=x", and "''..." for a name that itself
// starts with an apostrophe followed by what would be read as a guard.
bool guarded(std::string_view s) {
    return s.size() > 1 && s[0] == '\'' && (startsFormula(s.substr(1)) || s[1] == '\'');
}

// A name as a CSV cell: guarded with an apostrophe where it would run as a formula (or be read back as a
// guarded one), and quoted when it holds a comma, a quote, CR or LF; readCsvTable reads it back as it was.
std::string csvField(const std::string& s) {
    const std::string cell = startsFormula(s) || guarded(s) ? "'" + s : s;
    if (cell.find_first_of(",\"\n\r") == std::string::npos) return cell;
    std::string q = "\"";
    for (char c : cell) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

// A name cell as the table means it: a guard apostrophe taken off.
std::string nameOfCell(const std::string& cell) { return guarded(cell) ? cell.substr(1) : cell; }

// The CSV records of a table one by one: fields split at commas, quoted ones holding commas, quotes ("")
// and line breaks; a CR outside quotes is dropped (CRLF line ends). Each record knows the line it starts
// on, for messages.
class CsvRecords {
public:
    explicit CsvRecords(const std::string& text) : text_(text) {}

    // The next record that is not blank (only spaces outside quotes); false at the end of the text.
    bool next(std::vector<std::string>& fields, std::size_t& line) {
        while (pos_ < text_.size()) {
            line = ++line_;  // the record's first line; a line break inside quotes adds one more
            fields.assign(1, std::string());
            bool quoted = false, anyQuote = false;
            for (; pos_ < text_.size(); ++pos_) {
                const char c = text_[pos_];
                if (quoted) {
                    if (c == '"' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '"') fields.back() += '"', ++pos_;
                    else if (c == '"') quoted = false;
                    else fields.back() += c, line_ += c == '\n';
                } else if (c == '"') {
                    quoted = anyQuote = true;
                } else if (c == ',') {
                    fields.emplace_back();
                } else if (c == '\n') {
                    ++pos_;
                    break;
                } else if (c != '\r') {
                    fields.back() += c;
                }
            }
            if (quoted) throw InputError("line " + std::to_string(line) + ": a quoted field is not closed");
            const bool blank = !anyQuote && fields.size() == 1 && fields[0].find_first_not_of(' ') == std::string::npos;
            if (!blank) return true;
        }
        return false;
    }

private:
    const std::string& text_;
    std::size_t pos_ = 0, line_ = 0;
};

double parseNumber(const std::string& s, const std::string& where) {
    double v = 0.0;
    const char* b = s.data();
    const char* e = b + s.size();
    while (b < e && *b == ' ') ++b;
    while (e > b && e[-1] == ' ') --e;
    auto [p, ec] = std::from_chars(b, e, v);
    if (ec != std::errc() || p != e || b == e || !std::isfinite(v))
        throw InputError(where + ": '" + literalText(s) + "' is not a finite number");
    return v;
}

TargetPath parsePath(const std::string& s, const std::string& where) {
    if (s == "rotation") return TargetPath::Rotation;
    if (s == "translation") return TargetPath::Translation;
    if (s == "scale") return TargetPath::Scale;
    throw InputError(where + ": path '" + literalText(s) + "' is not rotation, translation or scale");
}

Interpolation parseInterpolation(const std::string& s, const std::string& where) {
    if (s.empty() || s == "LINEAR") return Interpolation::Linear;
    if (s == "STEP") return Interpolation::Step;
    throw InputError(where + ": interpolation '" + literalText(s) + "' is not LINEAR or STEP");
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

// Doubles at or beyond this round to infinity in float32: FLT_MAX plus half its ulp, where the tie goes
// to the even neighbour, which is 2^128. Checked in double so that no conversion ever overflows.
constexpr double kFloatOverflow = 0x1.ffffffp127;

bool fitsFloat(double v) { return std::abs(v) < kFloatOverflow; }

// A float32 quaternion of unit length keeps its squared length within ~2.4e-7 of 1 (decode's threshold
// too): further than that the row was not unit length and is repaired by normalizing.
constexpr double kUnitSquaredTolerance = 5e-7;

std::string channelName(const TableChannel& ch) { return ch.animation + "/" + ch.node + "/" + toString(ch.path); }

// Where a row's time or values are in the table: its CSV line, its JSON path, or (a table built in code)
// its channel and row number.
std::string rowWhere(const TableChannel& ch, std::size_t k, const char* jsonArray) {
    if (ch.rows[k].line) return "line " + std::to_string(ch.rows[k].line);
    if (!ch.where.empty() && ch.where[0] == '/') return ch.where + "/" + jsonArray + "/" + std::to_string(k);
    return "channel " + channelName(ch) + " row " + std::to_string(k + 1);
}

std::string valueWhere(const TableChannel& ch, std::size_t k, std::size_t i, const TableFormat& f) {
    const std::string column = ch.path == TargetPath::Rotation ? rotationColumns(f)[i] : std::string(1, char('x' + i));
    if (ch.rows[k].line) return rowWhere(ch, k, "values") + " " + column;
    if (!ch.where.empty() && ch.where[0] == '/')
        return rowWhere(ch, k, "values") + "/" + std::to_string(i) + " (" + column + ")";
    return rowWhere(ch, k, "values") + " " + column;
}

// The row's time as the file will store it, refused when no file can: negative, beyond float32, or not
// after the row before once both are float32 (two keys at one time, or out of order).
float checkedTime(const TableChannel& ch, std::size_t k) {
    const double t = ch.rows[k].time;
    auto fail = [&](const std::string& why) {
        return InputError(rowWhere(ch, k, "times") + ": time " + number(t) + " " + why);
    };
    if (!std::isfinite(t)) throw fail("is not a finite number");
    if (t < 0) throw fail("is negative");
    if (!fitsFloat(t)) throw fail("is beyond float32's range (glTF stores times as float32)");
    const float f = float(t) + 0.0f;  // + 0.0f: no -0 in a file
    if (k) {
        const double before = ch.rows[k - 1].time;
        if (!(t > before)) throw fail("does not increase (the row before is at " + number(before) + ")");
        if (fitsFloat(before) && !(f > float(before)))
            throw fail("is the same float32 time as the row before's " + number(before) +
                       " (glTF stores times as float32)");
    }
    return f;
}

// Every value of the row within float32's range: translations and scales are stored as float32, and
// a rotation component or angle that large has no meaning a file could keep.
void checkValues(const TableChannel& ch, std::size_t k, const TableFormat& f) {
    const std::vector<double>& v = ch.rows[k].values;
    for (std::size_t i = 0; i < v.size(); ++i) {
        if (!std::isfinite(v[i]))
            throw InputError(valueWhere(ch, k, i, f) + ": " + number(v[i]) + " is not a finite number");
        if (!fitsFloat(v[i]))
            throw InputError(valueWhere(ch, k, i, f) + ": " + number(v[i]) + " is beyond float32's range");
    }
}

// The row's rotation as a unit quaternion; `nonUnit` tells whether a quaternion row had to be
// normalized. Values are within float32's range (checkValues) but angles, axes and matrices can still
// give a non-finite or zero result, which is refused rather than stored.
Quat rotationOf(const TableChannel& ch, std::size_t k, const TableFormat& f, bool* nonUnit) {
    const std::vector<double>& v = ch.rows[k].values;
    auto where = [&] { return rowWhere(ch, k, "values"); };
    const double unit = f.degrees ? 1.0 / kDeg : 1.0;
    Quat q(1.0, 0.0, 0.0, 0.0);
    switch (f.representation) {
        case Representation::Quaternion: q = fromXYZW(v[0], v[1], v[2], v[3]); break;
        case Representation::Euler: q = fromEuler({v[0] * unit, v[1] * unit, v[2] * unit}, f.order); break;
        case Representation::AxisAngle:
            // fromAxisAngle takes an axis whose length underflows for no turn at all
            if (!(glm::length(glm::dvec3(v[0], v[1], v[2])) > 0) && v[3] != 0)
                throw InputError(where() + ": an axis of length 0");
            q = fromAxisAngle({v[0], v[1], v[2]}, v[3] * unit);
            break;
        case Representation::Matrix: {
            glm::dmat3 m;
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) m[c][r] = v[std::size_t(3 * r + c)];
            try {
                q = fromMatrix(m);
            } catch (const std::invalid_argument& e) {
                throw InputError(where() + ": " + e.what());
            }
            break;
        }
    }
    const double n2 = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
    const double n = std::sqrt(n2);
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w) || !std::isfinite(n))
        throw InputError(where() + ": not a rotation (its quaternion is not finite)");
    if (!(n > 1e-9)) throw InputError(where() + ": not a rotation (length " + number(n) + ")");
    if (nonUnit)
        *nonUnit = f.representation == Representation::Quaternion && std::abs(n2 - 1.0) > kUnitSquaredTolerance;
    return q / n;
}

// What readTable checks of each row once it is read, so a table that reads is one that imports.
void checkRow(const TableChannel& ch, std::size_t k, const TableFormat& f) {
    checkedTime(ch, k);
    checkValues(ch, k, f);
    if (ch.path == TargetPath::Rotation) rotationOf(ch, k, f, nullptr);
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

// A row held in a Table and written as JSON: the row (its time, values and flag), the JSON document's
// time, values array and flag, and its text, for a row of up to 9 values (a matrix); about 300 bytes
// for a quaternion row.
constexpr double kTableRowBytes = 640.0;

std::uint64_t tableMemoryLimit(const ExportOptions& o) { return o.maxMemory ? o.maxMemory : defaultMaxMemory(); }

[[noreturn]] void tooManyRows(double rows, const ExportOptions& o) {
    throw Error(ExitCode::Usage, "",
                "sampling at " + o.at->toString() + " fps would make about " + formatNumber(rows) +
                    " rows, more than the limit of " + std::to_string(o.maxRows));
}

}  // namespace

void exportRows(const Track& t, const ExportOptions& o, const std::function<void(TableRow&&)>& emit) {
    const double rows = rowsOf(t, o);
    if (!(rows <= double(o.maxRows))) tooManyRows(rows, o);
    std::vector<float> times = t.times;
    if (o.at && t.keyCount()) try {
            times = frameGrid(t.startTime(), t.endTime(), *o.at);
        } catch (const Error& e) {  // frame numbers beyond 2^52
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
            emit(std::move(row));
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
                const std::array<double, 3> a = k ? nearestEuler(q, e, o.format.order, previousEuler) : e.angles;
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
        emit(std::move(row));
    }
}

TableChannel exportTrack(const Track& t, const ExportOptions& o) {
    TableChannel ch;
    ch.path = t.path == TargetPath::Pointer && t.rotation ? TargetPath::Rotation : t.path;
    ch.interpolation = t.interpolation == Interpolation::Step ? Interpolation::Step : Interpolation::Linear;
    exportRows(t, o, [&](TableRow&& row) { ch.rows.push_back(std::move(row)); });
    return ch;
}

namespace {

// The columns of a CSV table: the rotation ones when it has a rotation channel, x,y,z when it has a
// translation or scale channel, and gimbal for Euler rotations.
struct CsvColumns {
    std::vector<std::string> rotation;
    bool vectors = false, gimbal = false;
    CsvColumns(const TableFormat& format, bool rotations, bool anyVectors)
        : rotation(rotations ? rotationColumns(format) : std::vector<std::string>{}),
          vectors(anyVectors),
          gimbal(rotations && format.representation == Representation::Euler) {}
    std::string header() const {
        std::string out = "time,animation,node,path,interpolation";
        for (const std::string& c : rotation) out += "," + c;
        if (vectors) out += ",x,y,z";
        if (gimbal) out += ",gimbal";
        return out + "\n";
    }
    // The names and kind of a channel as every one of its rows starts after the time: ",anim,node,path,interp".
    static std::string channelCells(const std::string& animation, const std::string& node, TargetPath path,
                                    Interpolation interpolation) {
        return "," + csvField(animation) + "," + csvField(node) + "," + toString(path) + "," + toString(interpolation);
    }
    void appendRow(std::string& out, const std::string& cells, bool isRot, const TableRow& r) const {
        out += timeText(r.time) + cells;
        for (std::size_t i = 0; i < rotation.size(); ++i) out += "," + (isRot ? number(r.values[i]) : std::string());
        if (vectors)
            for (std::size_t i = 0; i < 3; ++i) out += "," + (!isRot ? number(r.values[i]) : std::string());
        if (gimbal) out += isRot ? (r.gimbal ? ",1" : ",0") : ",";
        out += "\n";
    }
};

}  // namespace

std::string writeCsv(const Table& table) {
    bool rotations = false, vectors = false;
    for (const TableChannel& c : table.channels)
        rotations |= c.path == TargetPath::Rotation, vectors |= isVector(c.path);
    const CsvColumns columns(table.format, rotations, vectors);
    std::string out = columns.header();
    for (const TableChannel& c : table.channels) {
        const std::string cells = CsvColumns::channelCells(c.animation, c.node, c.path, c.interpolation);
        for (const TableRow& r : c.rows) columns.appendRow(out, cells, c.path == TargetPath::Rotation, r);
    }
    return out;
}

std::string writeJson(const Table& table) {
    Json channels = Json::array();
    for (const TableChannel& c : table.channels) {
        Json times = Json::array(), values = Json::array(), gimbal = Json::array();
        for (const TableRow& r : c.rows)
            times.push_back(r.time), values.push_back(r.values), gimbal.push_back(r.gimbal);
        Json ch = {{"animation", c.animation},
                   {"node", c.node},
                   {"path", toString(c.path)},
                   {"interpolation", toString(c.interpolation)},
                   {"columns", c.path == TargetPath::Rotation ? rotationColumns(table.format)
                                                              : std::vector<std::string>{"x", "y", "z"}},
                   {"times", times},
                   {"values", values}};
        if (c.path == TargetPath::Rotation && table.format.representation == Representation::Euler)
            ch["gimbal"] = gimbal;
        channels.push_back(std::move(ch));
    }
    return Json{{"format", toString(table.format)},
                {"units", table.format.degrees ? "degrees" : "radians"},
                {"channels", channels}}
               .dump(1) +
           "\n";
}

namespace {

// One channel of a JSON table, its rows checked as they are read (checkRow), so that an error names the
// first row at fault by its JSON path.
TableChannel readJsonChannel(const Json& c, const std::string& where, const TableFormat& format) {
    TableChannel ch;
    ch.where = where;
    // names and numbers alike: a node may be given as 3 or as "3"
    ch.animation = c.contains("animation")
                       ? (required(c, "animation").is_string() ? required(c, "animation").get<std::string>()
                                                               : required(c, "animation").dump())
                       : "0";
    ch.node = c.at("node").is_string() ? required(c, "node").get<std::string>() : required(c, "node").dump();
    ch.path = parsePath(c.at("path").get<std::string>(), where);
    ch.interpolationStated = c.contains("interpolation");
    ch.interpolation = parseInterpolation(c.value("interpolation", std::string("LINEAR")), where);
    const std::size_t width = ch.path == TargetPath::Rotation ? rotationColumns(format).size() : 3;
    const Json& times = c.at("times");
    const Json& values = c.at("values");
    if (!times.is_array() || !values.is_array()) throw InputError(where + ": times and values must be arrays");
    if (times.size() != values.size())
        throw InputError(where + ": " + std::to_string(times.size()) + " times but " + std::to_string(values.size()) +
                         " values");
    for (std::size_t k = 0; k < times.size(); ++k) {
        TableRow r;
        if (!times[k].is_number()) throw InputError(where + "/times/" + std::to_string(k) + ": not a number");
        r.time = times[k].get<double>();
        if (!values[k].is_array() || values[k].size() != width)
            throw InputError(where + "/values/" + std::to_string(k) + ": expected " + std::to_string(width) +
                             " numbers");
        for (std::size_t n = 0; n < width; ++n) {
            if (!values[k][n].is_number())
                throw InputError(where + "/values/" + std::to_string(k) + "/" + std::to_string(n) + ": not a number");
            r.values.push_back(values[k][n].get<double>());
        }
        ch.rows.push_back(std::move(r));
        checkRow(ch, k, format);
    }
    return ch;
}

Table readJsonTable(const std::string& text) {
    Table t;
    Json j;
    try {
        j = parseJson(text);  // nesting capped like every JSON the tool reads
    } catch (const InputError& e) {
        throw InputError(std::string("malformed JSON: ") + e.what());
    }
    // nlohmann's own exceptions (a missing key, a string where a number goes) become one line naming
    // the channel they are in, or the table when they are outside any
    try {
        auto f = parseRepresentation(j.at("format").get<std::string>());
        if (!f)
            throw InputError("/format: '" + literalText(j["format"].get<std::string>()) +
                             "' is not quat, euler:ORDER, axis-angle or matrix");
        t.format = *f;
        t.format.degrees = j.value("units", std::string("degrees")) != "radians";
        const Json& chans = j.at("channels");
        if (!chans.is_array()) throw InputError("/channels: not an array");
        for (std::size_t i = 0; i < chans.size(); ++i) {
            const std::string where = "/channels/" + std::to_string(i);
            try {
                t.channels.push_back(readJsonChannel(chans[i], where, t.format));
            } catch (const Json::exception& e) {
                throw InputError(where + ": malformed channel: " + e.what());
            }
        }
    } catch (const Json::exception& e) {
        throw InputError(std::string("malformed table: ") + e.what());
    }
    return t;
}

// A CSV table's header: where each column is, and the rotation format its rotation columns name.
struct CsvHeader {
    std::vector<std::string> fields;
    std::map<std::string, std::size_t> column;
    std::vector<std::string> rotation;  // the rotation columns, in the header's order
    bool hasXYZ = false;

    std::size_t operator[](const std::string& name) const { return column.at(name); }
    bool has(const std::string& name) const { return column.count(name) != 0; }
};

// Reads up to the first record that is not blank, which must be the header; sets the table's format from it.
CsvHeader readCsvHeader(CsvRecords& records, TableFormat& format) {
    CsvHeader h;
    std::size_t line = 0;
    if (!records.next(h.fields, line)) h.fields.clear();
    if (h.fields.empty()) throw InputError("the table is empty");
    for (std::size_t i = 0; i < h.fields.size(); ++i) h.column[h.fields[i]] = i;
    for (const char* required : {"time", "node", "path"})
        if (!h.has(required)) throw InputError("line 1: no '" + std::string(required) + "' column");
    // The rotation columns are what is left between the known ones: they must name one format.
    for (const std::string& name : h.fields)
        if (name != "time" && name != "animation" && name != "node" && name != "path" && name != "interpolation" &&
            name != "x" && name != "y" && name != "z" && name != "gimbal")
            h.rotation.push_back(name);
    if (!h.rotation.empty()) {
        auto f = formatOfColumns(h.rotation);
        if (!f) {
            std::string list;
            for (const std::string& r : h.rotation) list += (list.empty() ? "" : ",") + r;
            throw InputError("line 1: columns " + list +
                             " are not those of quat, euler:ORDER (X_deg,Y_deg,Z_deg), axis-angle or matrix");
        }
        format = *f;
    }
    h.hasXYZ = h.has("x") && h.has("y") && h.has("z");
    return h;
}

// One data line: a row of the channel it names, which starts a new channel unless it continues the last
// one (a table's channels are runs of consecutive lines).
void readCsvRow(const std::vector<std::string>& f, const CsvHeader& h, std::size_t lineNo, Table& t) {
    const std::string where = "line " + std::to_string(lineNo);
    if (f.size() != h.fields.size())
        throw InputError(where + ": " + std::to_string(f.size()) + " fields, the header has " +
                         std::to_string(h.fields.size()));
    const std::string anim = h.has("animation") ? nameOfCell(f[h["animation"]]) : "0";
    const std::string node = nameOfCell(f[h["node"]]);
    const TargetPath path = parsePath(f[h["path"]], where);
    const std::string interpText = h.has("interpolation") ? f[h["interpolation"]] : "";
    const Interpolation interp = parseInterpolation(interpText, where);
    if (t.channels.empty() || t.channels.back().animation != anim || t.channels.back().node != node ||
        t.channels.back().path != path) {
        TableChannel ch;
        ch.animation = anim, ch.node = node, ch.path = path, ch.interpolation = interp;
        ch.interpolationStated = !interpText.empty();
        ch.where = where;
        t.channels.push_back(std::move(ch));
    }
    TableChannel& ch = t.channels.back();
    if (ch.interpolation != interp || ch.interpolationStated != !interpText.empty())
        throw InputError(where + ": the interpolation changes inside a channel");
    TableRow r;
    r.line = lineNo;
    r.time = parseNumber(f[h["time"]], where + " time");
    if (path == TargetPath::Rotation) {
        if (h.rotation.empty()) throw InputError(where + ": a rotation row, but the header has no rotation columns");
        for (const std::string& c : h.rotation) r.values.push_back(parseNumber(f[h[c]], where + " " + c));
    } else {
        if (!h.hasXYZ)
            throw InputError(where + ": a " + std::string(toString(path)) +
                             " row, but the header has no x,y,z columns");
        for (const char* c : {"x", "y", "z"}) r.values.push_back(parseNumber(f[h[c]], where + " " + c));
    }
    ch.rows.push_back(std::move(r));
    checkRow(ch, ch.rows.size() - 1, t.format);
}

Table readCsvTable(const std::string& text) {
    Table t;
    CsvRecords records(text);
    const CsvHeader header = readCsvHeader(records, t.format);
    std::vector<std::string> fields;
    std::size_t line = 0;
    while (records.next(fields, line)) readCsvRow(fields, header, line, t);
    return t;
}

}  // namespace

Table readTable(const std::string& text, bool json) { return json ? readJsonTable(text) : readCsvTable(text); }

Track importChannel(const TableChannel& ch, const TableFormat& format, const Track& kind, std::size_t* normalized) {
    Track t;
    t.node = kind.node, t.path = kind.path, t.pointer = kind.pointer, t.rotation = kind.rotation;
    t.components = kind.components, t.sourceSampler = kind.sourceSampler;
    t.interpolation = ch.interpolationStated                      ? ch.interpolation
                      : kind.interpolation == Interpolation::Step ? Interpolation::Step
                                                                  : Interpolation::Linear;
    const std::size_t width = t.rotation ? rotationColumns(format).size() : std::size_t(t.components);
    t.times.reserve(ch.rows.size());
    t.values.reserve(ch.rows.size() * std::size_t(t.components));
    std::size_t repaired = 0;
    for (std::size_t k = 0; k < ch.rows.size(); ++k) {
        if (ch.rows[k].values.size() != width)
            throw InputError(rowWhere(ch, k, "values") + ": " + std::to_string(ch.rows[k].values.size()) +
                             " values, not " + std::to_string(width));
        t.times.push_back(checkedTime(ch, k));
        checkValues(ch, k, format);
        if (t.rotation) {
            bool nonUnit = false;
            float q[4];
            nearestFloatRotation(rotationOf(ch, k, format, &nonUnit), q);
            repaired += nonUnit;
            t.values.insert(t.values.end(), q, q + 4);
        } else {
            for (double v : ch.rows[k].values) t.values.push_back(float(v));
        }
    }
    if (t.times.empty()) throw InputError((ch.where.empty() ? "channel " + channelName(ch) : ch.where) + ": no rows");
    alignHemispheres(t);
    if (normalized) *normalized = repaired;
    return t;
}

Track mergeChannel(const TableChannel& ch, const TableFormat& format, const Track& existing, ImportMode mode,
                   ChannelImport* stats) {
    const std::string where = (ch.where.empty() ? "" : ch.where + ": ") + "channel " + channelName(ch);
    if (mode == ImportMode::Merge && existing.interpolation == Interpolation::CubicSpline)
        throw InputError(where +
                         " is CUBICSPLINE in the file, and a table has no tangents to merge its rows with"
                         " (`replace` makes the channel exactly the table's rows)");
    if (mode == ImportMode::Merge && ch.interpolationStated && ch.interpolation != existing.interpolation)
        throw InputError(where + " is " + toString(existing.interpolation) + " in the file but " +
                         toString(ch.interpolation) +
                         " in the table: merging would change the curve between the keys the table leaves out"
                         " (`replace` makes the channel exactly the table's rows)");
    ChannelImport s;
    s.animation = ch.animation, s.node = ch.node, s.path = ch.path;
    Track rows = importChannel(ch, format, existing, &s.normalized);
    // Both key lists are strictly increasing float32 times: one walk pairs the equal ones.
    const std::size_t width = std::size_t(rows.components);
    Track merged = rows;
    if (mode == ImportMode::Merge) merged.times.clear(), merged.values.clear();
    std::size_t i = 0, k = 0;
    const std::size_t n = existing.keyCount(), m = rows.keyCount();
    while (i < n || k < m) {
        const bool fromFile = k == m || (i < n && existing.times[i] < rows.times[k]);
        const bool same = i < n && k < m && existing.times[i] == rows.times[k];
        if (fromFile) {
            if (mode == ImportMode::Merge) {
                merged.times.push_back(existing.times[i]);
                merged.values.insert(merged.values.end(), existing.value(i), existing.value(i) + width);
                ++s.kept;
            } else {
                ++s.removed;
            }
            ++i;
            continue;
        }
        ++(same ? s.replaced : s.added);
        if (mode == ImportMode::Merge) {
            merged.times.push_back(rows.times[k]);
            merged.values.insert(merged.values.end(), rows.value(k), rows.value(k) + width);
        }
        i += same;
        ++k;
    }
    // The rows were aligned among themselves; next to kept keys they may sit in the other hemisphere.
    if (mode == ImportMode::Merge) alignHemispheres(merged);
    if (stats) *stats = s;
    return merged;
}

}  // namespace retime

#include "retime/impl/decode.hpp"
#include "retime/impl/encode.hpp"

namespace retime {

namespace {

std::vector<std::string> nodeNames(const Document& doc) {
    std::vector<std::string> n;
    if (doc.json.contains("nodes"))
        for (const Json& node : required(doc.json, "nodes")) n.push_back(node.value("name", std::string()));
    return n;
}

std::vector<std::string> animationNames(const Document& doc) {
    std::vector<std::string> n;
    for (std::size_t a = 0; a < animationCount(doc); ++a) n.push_back(animationName(doc, a));
    return n;
}

// The label the table writes for an entry: refused, rather than written, when it would import onto
// another entry.
const std::string& labelOf(const std::vector<std::string>& labels, const std::vector<std::string>& names, std::size_t i,
                           const char* kind) {
    if (labels[i].empty())
        throw InputError(std::string(kind) + " " + describeEntry(i, names[i]) +
                         " has no name of its own, and its number is another " + kind +
                         "'s name: a table could not tell the two apart");
    return labels[i];
}

TargetPath tablePath(const Track& t) {
    return t.path == TargetPath::Pointer && t.rotation ? TargetPath::Rotation : t.path;
}

}  // namespace

std::vector<TableSource> selectTableChannels(const Document& doc, const TableSelection& sel,
                                             const ExportOptions& options) {
    std::vector<TableSource> chosen;
    const std::vector<std::string> anims = animationNames(doc), animLabels = entryLabels(anims);
    const std::vector<std::string> nodes = nodeNames(doc), nodeLabels = entryLabels(nodes);
    std::vector<std::size_t> chosenAnims;
    if (sel.animation) {
        chosenAnims.push_back(lookupEntry("animation", *sel.animation, anims));
    } else {
        for (std::size_t a = 0; a < anims.size(); ++a) chosenAnims.push_back(a);
    }
    std::vector<int> chosenNodes;
    for (const std::string& n : sel.nodes) chosenNodes.push_back(int(lookupEntry("node", n, nodes)));
    double total = 0.0;
    for (std::size_t a : chosenAnims)
        for (std::size_t c = 0; c < channelCount(doc, a); ++c) {
            Track t = decodeChannel(doc, a, c);
            const TargetPath path = tablePath(t);
            if (std::find(sel.paths.begin(), sel.paths.end(), path) == sel.paths.end()) continue;
            if (path == TargetPath::Rotation && !t.rotation) continue;
            if (!chosenNodes.empty() && std::find(chosenNodes.begin(), chosenNodes.end(), t.node) == chosenNodes.end())
                continue;
            if (t.node < 0) continue;
            total += rowsOf(t, options);
            if (!(total <= double(options.maxRows))) tooManyRows(total, options);
            TableSource source;
            source.animation = labelOf(animLabels, anims, a, "animation");
            source.node = labelOf(nodeLabels, nodes, std::size_t(t.node), "node");
            source.track = std::move(t);
            chosen.push_back(std::move(source));
        }
    return chosen;
}

double tableRows(const std::vector<TableSource>& channels, const ExportOptions& options) {
    double rows = 0.0;
    for (const TableSource& c : channels) rows += rowsOf(c.track, options);
    return rows;
}

Table exportTable(const std::vector<TableSource>& channels, const ExportOptions& options) {
    // Held whole (and, as JSON, again as its document): refused, with the way out, past the memory limit.
    const double rows = tableRows(channels, options), limit = double(tableMemoryLimit(options));
    if (rows * kTableRowBytes > limit)
        throw Error(ExitCode::Usage, "",
                    "a table of about " + formatNumber(rows, 3) + " rows needs about " +
                        formatNumber(rows * kTableRowBytes / double(1 << 20), 3) + " MB of memory, more than the " +
                        formatNumber(limit / double(1 << 20), 3) +
                        " MB `maxMemory` allows; CSV is written as it is made (any size), or sample at a lower rate");
    Table table;
    table.format = options.format;
    for (const TableSource& c : channels) {
        TableChannel ch = exportTrack(c.track, options);
        ch.animation = c.animation;
        ch.node = c.node;
        table.channels.push_back(std::move(ch));
    }
    return table;
}

Table exportTable(const Document& doc, const TableSelection& sel, const ExportOptions& options) {
    return exportTable(selectTableChannels(doc, sel, options), options);
}

void writeCsv(std::ostream& out, const std::vector<TableSource>& channels, const ExportOptions& options) {
    bool rotations = false, vectors = false;
    for (const TableSource& c : channels)
        rotations |= tablePath(c.track) == TargetPath::Rotation, vectors |= isVector(tablePath(c.track));
    const CsvColumns columns(options.format, rotations, vectors);
    std::string text = columns.header();
    // Rows go out in pieces of about this many bytes: the table is never held, only the piece.
    constexpr std::size_t kPiece = std::size_t(1) << 16;
    for (const TableSource& c : channels) {
        const TargetPath path = tablePath(c.track);
        const Interpolation interpolation =
            c.track.interpolation == Interpolation::Step ? Interpolation::Step : Interpolation::Linear;
        const std::string cells = CsvColumns::channelCells(c.animation, c.node, path, interpolation);
        exportRows(c.track, options, [&](TableRow&& row) {
            columns.appendRow(text, cells, path == TargetPath::Rotation, row);
            if (text.size() >= kPiece) out.write(text.data(), std::streamsize(text.size())), text.clear();
        });
    }
    out.write(text.data(), std::streamsize(text.size()));
}

ImportSummary applyTable(Document& doc, const Table& table, ImportMode mode) {
    const std::vector<std::string> anims = animationNames(doc), nodes = nodeNames(doc);
    std::map<std::size_t, Clip> clips;
    std::map<std::pair<std::size_t, std::size_t>, bool> imported;
    ImportSummary summary;
    for (const TableChannel& ch : table.channels) {
        const std::string where = ch.where.empty() ? "" : ch.where + ": ";
        // The table's fault, not the options': bad input, named by the table's line or JSON path.
        const std::optional<std::size_t> animation = findEntry(ch.animation, anims), node = findEntry(ch.node, nodes);
        if (!animation) throw InputError(where + noSuchEntry("animation", ch.animation, anims));
        if (!node) throw InputError(where + noSuchEntry("node", ch.node, nodes));
        const int a = int(*animation), n = int(*node);
        Clip& clip = clips[std::size_t(a)];
        if (clip.tracks.empty()) {
            clip.sourceIndex = a;
            clip.name = anims[std::size_t(a)];
            // A channel that does not decode is the document's fault, not the table's: an Error, which
            // the caller names by the document's file rather than the table's.
            for (std::size_t c = 0; c < channelCount(doc, std::size_t(a)); ++c) try {
                    Track t = decodeChannel(doc, std::size_t(a), c);
                    t.keepSource = true;
                    clip.tracks.push_back(std::move(t));
                } catch (const InputError& e) {
                    throw Error(ExitCode::BadInput, "", e.what());
                }
        }
        bool found = false;
        for (std::size_t c = 0; c < clip.tracks.size(); ++c) {
            Track& t = clip.tracks[c];
            if (t.node != n || tablePath(t) != ch.path || (ch.path == TargetPath::Rotation && !t.rotation)) continue;
            if (imported[{std::size_t(a), c}])
                throw InputError(where + "the table holds channel " + ch.animation + "/" + ch.node + "/" +
                                 toString(ch.path) + " twice");
            ChannelImport stats;
            t = mergeChannel(ch, table.format, t, mode, &stats);
            summary.channels.push_back(std::move(stats));
            imported[{std::size_t(a), c}] = true;
            found = true;
            break;
        }
        if (!found)
            throw InputError(where + "animation '" + literalText(ch.animation) + "' has no " +
                             std::string(toString(ch.path)) + " channel for node '" + literalText(ch.node) + "'");
    }
    std::vector<Clip> list;
    for (auto& [a, c] : clips) list.push_back(std::move(c));
    encodeAnimations(doc, std::move(list));
    return summary;
}

ChannelImport ImportSummary::total() const {
    ChannelImport t;
    for (const ChannelImport& c : channels) {
        t.replaced += c.replaced, t.added += c.added, t.kept += c.kept, t.removed += c.removed;
        t.normalized += c.normalized;
    }
    return t;
}

std::string summaryLine(const ImportSummary& summary) {
    auto count = [](std::size_t n, const char* one, const char* many) {
        return std::to_string(n) + " " + (n == 1 ? one : many);
    };
    const ChannelImport t = summary.total();
    std::string line = "imported " + count(summary.channels.size(), "channel", "channels") + ": " +
                       count(t.replaced, "key", "keys") + " replaced, " + std::to_string(t.added) + " added, " +
                       std::to_string(t.kept) + " kept";
    if (t.removed) line += ", " + std::to_string(t.removed) + " removed";
    if (t.normalized) line += "; " + count(t.normalized, "quaternion row", "quaternion rows") + " normalized";
    return line;
}

}  // namespace retime
