#pragma once
// Tracks as tables, for people and other tools: rotations in a chosen representation (quaternion, Euler
// angles in one of six orders, axis-angle, matrix), translations and scales as x, y, z; written and read
// as CSV or JSON whose header says the representation, so a table goes back in as it came out.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "retime/document.hpp"
#include "retime/rate.hpp"
#include "retime/rotation.hpp"
#include "retime/track.hpp"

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
    bool gimbal = false;  // Euler: the middle angle within the threshold of +-90 degrees
};

struct TableChannel {
    std::string animation;  // name, or index when the name is empty or not unique
    std::string node;       // likewise
    TargetPath path = TargetPath::Rotation;
    Interpolation interpolation = Interpolation::Linear;  // LINEAR or STEP
    std::vector<TableRow> rows;
};

struct Table {
    TableFormat format;
    std::vector<TableChannel> channels;
};

struct ExportOptions {
    TableFormat format;
    std::optional<FrameRate> at;         // sample at this rate instead of the channel's own keys
    double gimbalThresholdDegrees = 1.0;
    // Refuse (Error, Usage) a table of more rows than this, estimated before any is made: sampling a
    // clip of absurd length at a rate must not run out of memory (the same default as --max-keys).
    std::uint64_t maxRows = 50'000'000;
};

// One channel's rows. Euler angles are continuous: each row takes, of the two angle triples that give
// its rotation, the one nearest the previous row's, with every angle unwrapped by whole turns (the
// curve editors' Euler filter). CUBICSPLINE channels give their key values (or samples), as LINEAR.
TableChannel exportTrack(const Track& track, const ExportOptions& options);

std::string writeCsv(const Table& table);
std::string writeJson(const Table& table);
// Throws InputError naming the line (CSV) or the JSON path for anything malformed: unknown columns,
// a wrong number of values, a time that is not a number or not increasing within a channel.
Table readTable(const std::string& text, bool json);

// The rows of a channel as a track of `kind` (rotations converted to unit quaternions: matrices by the
// largest-diagonal branch after re-orthonormalizing, Euler angles in the table's order; hemispheres
// aligned). Throws InputError for a row that is no rotation (a singular matrix, a zero quaternion).
Track importChannel(const TableChannel& channel, const TableFormat& format, const Track& kind);

}  // namespace retime

namespace retime {

// Which channels a table covers: animations and nodes by name or index (empty = all), and paths.
struct TableSelection {
    std::optional<std::string> animation;
    std::vector<std::string> nodes;
    std::vector<TargetPath> paths{TargetPath::Rotation};
};

// Every selected channel of the document as a table. Throws Error(Usage) for an animation or node that
// does not exist, naming the ones that do.
Table exportTable(const Document& doc, const TableSelection& selection, const ExportOptions& options);

// Writes each table channel back into the matching channel (animation + node + path) of the document,
// converted and hemisphere-aligned; every other channel keeps its sampler and accessors byte for byte.
// Throws InputError when the table names an animation, node or channel the document does not have.
void applyTable(Document& doc, const Table& table);

}  // namespace retime
