#pragma once
// Tracks as tables, for people and other tools: rotations in a chosen representation (quaternion, Euler
// angles in one of six orders, axis-angle, matrix), translations and scales as x, y, z; written and read
// as CSV or JSON whose header says the representation, so a table goes back in as it came out.
#include <cstdint>
#include <functional>
#include <ostream>
#include <optional>
#include <string>
#include <vector>

#include "retime/document.hpp"
#include "retime/impl/rate.hpp"
#include "retime/impl/rotation.hpp"
#include "retime/impl/track.hpp"

namespace retime {

enum class Representation { Quaternion, Euler, AxisAngle, Matrix };

struct TableFormat {
    Representation representation = Representation::Quaternion;
    EulerOrder order = EulerOrder::XYZ;  // for Euler
    bool degrees = true;                 // Euler and axis-angle angles
};
// "quat", "euler:XYZ", "axis-angle", "matrix"; nothing for anything else.
std::optional<TableFormat> parseRepresentation(const std::string& text);
std::string toString(const TableFormat& f);  // "euler:ZXY"

// Column names of a rotation in the format: qx,qy,qz,qw; the three axes in order with their unit
// (X_deg,Y_deg,Z_deg for XYZ); ax,ay,az,angle_deg; m00..m22 (row, column).
std::vector<std::string> rotationColumns(const TableFormat& f);

struct TableRow {
    double time = 0.0;
    std::vector<double> values;
    bool gimbal = false;   // Euler: the middle angle within the threshold of +-90 degrees
    std::size_t line = 0;  // the CSV line it was read from (0: not from CSV), for errors found later
};

struct TableChannel {
    std::string animation;  // name, or index when the name is empty or not unique
    std::string node;       // likewise
    TargetPath path = TargetPath::Rotation;
    Interpolation interpolation = Interpolation::Linear;  // LINEAR or STEP
    // False when the table left the interpolation out (no column, an empty cell, no JSON key): importing
    // then keeps the channel's own rather than imposing LINEAR on a STEP channel.
    bool interpolationStated = true;
    std::string where;  // where it was read from, for errors: "line 7" (its first CSV row) or "/channels/2"
    std::vector<TableRow> rows;
};

struct Table {
    TableFormat format;
    std::vector<TableChannel> channels;
};

struct ExportOptions {
    TableFormat format;
    std::optional<FrameRate> at;  // sample at this rate instead of the channel's own keys
    double gimbalThresholdDegrees = 1.0;
    // Refuse (Error, Usage) a table of more rows than this, estimated before any is made: sampling a
    // clip of absurd length at a rate must not run out of memory (the same default as --max-keys).
    std::uint64_t maxRows = 50'000'000;
    // Refuse (Error, Usage) a table to be held whole (exportTable, and so JSON) that would need more
    // memory than this, estimated from its rows; 0: defaultMaxMemory() (pipeline.hpp). writeCsv to a
    // stream holds no table, so any size is written.
    std::uint64_t maxMemory = 0;
};

// One channel's rows. Euler angles are continuous: each row takes, of the two angle triples that give
// its rotation, the one nearest the previous row's, with every angle unwrapped by whole turns (the
// curve editors' Euler filter). CUBICSPLINE channels give their key values (or samples), as LINEAR.
TableChannel exportTrack(const Track& track, const ExportOptions& options);
// The same rows one at a time, to `row`, none of them kept.
void exportRows(const Track& track, const ExportOptions& options, const std::function<void(TableRow&&)>& row);

std::string writeCsv(const Table& table);
std::string writeJson(const Table& table);
// Throws InputError naming the line (CSV) or the JSON path for anything malformed or that no glTF file
// can hold: unknown columns, a wrong number of values, a value that is not a number; a time that is
// negative, beyond float32's range, or not increasing within a channel once rounded to float32 (what
// the file stores); a value beyond float32's range; a rotation row that is no rotation (a zero or
// non-finite quaternion, a singular matrix, angles whose quaternion is not finite).
Table readTable(const std::string& text, bool json);

// The rows of a channel as a track of `kind` (rotations converted to unit quaternions: matrices by the
// largest-diagonal branch after re-orthonormalizing, Euler angles in the table's order; hemispheres
// aligned), with the table's interpolation. Checks every row as readTable does (a table may be built in
// code) and throws InputError naming the row. `normalized`, when given, receives the number of quaternion
// rows whose length was not 1 beyond float32 rounding (normalized here: counted as repaired).
Track importChannel(const TableChannel& channel, const TableFormat& format, const Track& kind,
                    std::size_t* normalized = nullptr);

// What importing did to one channel. Keys are matched by float32 time, as the file stores them.
struct ChannelImport {
    std::string animation, node;  // as the table names them
    TargetPath path = TargetPath::Rotation;
    std::size_t replaced = 0;    // keys at a row's time, now holding the row's value
    std::size_t added = 0;       // rows at times the channel had no key at
    std::size_t kept = 0;        // keys no row touched (merge only)
    std::size_t removed = 0;     // keys no row touched, gone (--replace only)
    std::size_t normalized = 0;  // quaternion rows not of unit length, normalized
};

enum class ImportMode {
    Merge,    // the rows replace the keys at their times and add the others; every other key stays
    Replace,  // the channel becomes exactly the table's rows
};

// The channel `existing` with the table's rows imported by `mode`: merged in time order (hemispheres
// re-aligned over the whole channel, so a kept key may change sign, never rotation), or in its place.
// Merging keeps the channel's interpolation: it throws InputError for a CUBICSPLINE channel (a table has
// no tangents) and for a stated interpolation that differs from the channel's (the keys not in the
// table would change their curve). Replacing takes the table's interpolation (the channel's own when the
// table states none, LINEAR for a CUBICSPLINE channel). The result is stored as float32.
Track mergeChannel(const TableChannel& channel, const TableFormat& format, const Track& existing, ImportMode mode,
                   ChannelImport* stats = nullptr);

}  // namespace retime

namespace retime {

// Which channels a table covers: animations and nodes by name or index (empty = all), and paths.
struct TableSelection {
    std::optional<std::string> animation;
    std::vector<std::string> nodes;
    std::vector<TargetPath> paths{TargetPath::Rotation};
};

// A selected channel, decoded, with the names a table gives it (its label, unique in the file).
struct TableSource {
    std::string animation, node;
    Track track;
};

// The selected channels of the document, in file order, before any row is made. Throws Error(Usage) for
// an animation or node that does not exist, naming the ones that do, and for more rows than maxRows.
std::vector<TableSource> selectTableChannels(const Document& doc, const TableSelection& selection,
                                             const ExportOptions& options);
// The rows they give: keys, or frames at the export rate.
double tableRows(const std::vector<TableSource>& channels, const ExportOptions& options);

// Every selected channel of the document as a table. Throws Error(Usage) for an animation or node that
// does not exist, naming the ones that do, and for a table that would need more than maxMemory.
Table exportTable(const Document& doc, const TableSelection& selection, const ExportOptions& options);
Table exportTable(const std::vector<TableSource>& channels, const ExportOptions& options);

// The CSV writeCsv(exportTable(...)) gives, byte for byte, written to `out` a piece at a time as the rows
// are made: memory does not grow with the table.
void writeCsv(std::ostream& out, const std::vector<TableSource>& channels, const ExportOptions& options);

struct ImportSummary {
    std::vector<ChannelImport> channels;  // in table order
    ChannelImport total() const;          // the counts added up (names empty)
};

// Writes each table channel into the matching channel (animation + node + path) of the document by
// mergeChannel; every other channel keeps its sampler and accessors byte for byte. Throws InputError,
// naming where in the table, when it names an animation, node or channel the document does not have or
// one channel twice, or when mergeChannel refuses; Error (BadInput, no path) when a channel of the
// document itself does not decode. The document is unchanged by either.
ImportSummary applyTable(Document& doc, const Table& table, ImportMode mode = ImportMode::Merge);

// "imported 2 channels: 1 key replaced, 0 added, 1742 kept" (", N removed" and "; N quaternion rows
// normalized" when there are any).
std::string summaryLine(const ImportSummary& summary);

}  // namespace retime
