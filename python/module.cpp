// gltf_retime._core: the library's in-memory entry (retime/retime.hpp) for Python. The keyword mapping
// and the checks of types and ranges live in gltf_retime/__init__.py; values written as text (rates, trims,
// vertex distances, byte counts) are read here by the parsers the CLI's flags use. This file turns a
// JobOptions into a run, a FileReport into a Report, and retime::Error into the module's exceptions, with
// the GIL released while the library works.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <span>
#include <thread>

#include "retime/impl/json_text.hpp"
#include "retime/retime.hpp"

namespace py = pybind11;

namespace {

// The exception classes, created once at import (PyErr_NewException keeps them alive with the module).
struct ErrorTypes {
    PyObject* error = nullptr;   // gltf_retime.Error: any failure of the library (exit code 1 and others)
    PyObject* usage = nullptr;   // exit 2
    PyObject* gate = nullptr;    // exit 3, with .report
    PyObject* input = nullptr;   // exit 4
    PyObject* output = nullptr;  // exit 5
};
ErrorTypes types;

// The library's messages name options by their JobOptions field in backticks; a Python user sets them by
// keyword, so the message says the keyword.
std::string keywordOf(const std::string& field) {
    static const std::pair<const char*, const char*> names[] = {
        {"animations", "animations"},
        {"animation", "animations"},
        {"compression", "compress"},
        {"inPlace", "in_place"},
        {"maxErrorDegrees", "max_error"},
        {"maxKeys", "max_keys"},
        {"maxMemory", "max_memory"},
        {"maxVertexError", "max_vertex_error"},
        {"maxWeightError", "max_weight_error"},
        {"maxWork", "max_work"},
        {"output", "dst"},
        {"read.allowRoots", "allow_roots"},
        {"read.maxResourceBytes", "max_resource_bytes"},
        {"read.strict", "strict"},
        {"reduce.enabled", "reduce"},
        {"reduce.quantizeBits", "quantize_rotations"},
        {"reduce.tolerances.rotationDegrees", "rotation_tolerance"},
        {"reduce.tolerances.scale", "scale_tolerance"},
        {"reduce.tolerances.translation", "translation_tolerance"},
        {"reduce.tolerances.weights", "weights_tolerance"},
        {"reduce.vertexTolerance", "vertex_tolerance"},
        {"repair", "repair"},
        {"repairTimes", "repair_times"},
        {"timing.duration", "duration"},
        {"timing.rate", "fps"},
        {"timing.speed", "speed"},
        {"timing.trim", "trim"},
    };
    for (const auto& [f, k] : names)
        if (field == f) return k;
    return field;
}

std::string inKeywords(const std::string& message) { return retime::withOptionNames(message, keywordOf); }

// A run's report, with what the job measured: figures of a run that measured nothing are None.
struct Report {
    retime::FileReport file;
    bool measured = true;

    std::optional<double> maxRotationDegrees() const {
        if (!measured) return std::nullopt;
        for (const retime::AnimationReport& a : file.animations)
            for (const retime::ChannelReport& c : a.channels)
                if (c.deviation && c.path == retime::TargetPath::Rotation) return file.totals().maxRotationDegrees;
        return std::nullopt;  // no rotation channel was measured
    }
    std::optional<double> maxVertexDeviation() const { return measured ? file.totals().maxVertexDeviation : std::nullopt; }
    std::optional<double> maxNodeDisplacement() const { return measured ? file.totals().maxNodeDisplacement : std::nullopt; }
    std::optional<double> maxWeightDeviation() const { return measured ? file.totals().maxWeightDeviation : std::nullopt; }
};

py::object jsonToPython(const retime::Json& j) {
    const std::string text = retime::dumpJson(j);
    return py::module_::import("json").attr("loads")(py::bytes(text));
}

[[noreturn]] void raise(PyObject* type, const retime::Error& e, const Report* report) {
    const std::string message = (e.path.empty() ? "" : e.path + ": ") + inKeywords(e.what());
    py::object exc = py::reinterpret_borrow<py::object>(type)(message);
    exc.attr("code") = int(e.code);
    exc.attr("path") = e.path;
    if (report) exc.attr("report") = py::cast(*report);
    PyErr_SetObject(type, exc.ptr());
    throw py::error_already_set();
}

void translate(std::exception_ptr p) {
    try {
        if (p) std::rethrow_exception(p);
    } catch (const retime::GateError& e) {
        Report r{e.report, true};
        raise(types.gate, e, &r);
    } catch (const retime::Error& e) {
        PyObject* type = e.code == retime::ExitCode::Usage          ? types.usage
                         : e.code == retime::ExitCode::BadInput     ? types.input
                         : e.code == retime::ExitCode::OutputFailed ? types.output
                         : e.code == retime::ExitCode::ErrorGate    ? types.gate
                                                                    : types.error;
        raise(type, e, nullptr);
    } catch (const retime::InputError& e) {
        raise(types.input, retime::Error(retime::ExitCode::BadInput, "", e.what()), nullptr);
    }
}

// threads = 0 asks for one per core, as the CLI's default -j does for one file.
retime::JobOptions withThreads(retime::JobOptions job) {
    if (job.threads < 1) job.threads = int(std::max(1u, std::thread::hardware_concurrency()));
    return job;
}

Report runFile(const std::string& src, const std::string& dst, const retime::JobOptions& options) {
    const retime::JobOptions job = withThreads(options);
    py::gil_scoped_release unlocked;
    return Report{retime::processFile(src, dst, job), job.measure};
}

py::tuple runBytes(const py::buffer& data, const retime::JobOptions& options) {
    const retime::JobOptions job = withThreads(options);
    // The buffer stays exported (a bytearray cannot be resized) until `view` goes, after the GIL is back.
    const py::buffer_info view = data.request();
    if (view.ndim != 1 || view.itemsize != 1) throw py::type_error("resample_bytes takes bytes (a GLB or a self-contained .gltf)");
    const std::span<const std::byte> bytes(static_cast<const std::byte*>(view.ptr), std::size_t(view.size));
    Report report;
    std::vector<std::byte> glb;
    {
        py::gil_scoped_release unlocked;
        retime::Document doc = retime::readDocument(bytes, job.read);
        report = Report{retime::run(doc, job), job.measure};
        glb = retime::writeGlb(doc);
    }
    return py::make_tuple(py::bytes(reinterpret_cast<const char*>(glb.data()), glb.size()), report);
}

// What `gltf-retime inspect --json FILE` prints for the file, option names as keywords.
py::object inspectFile(const std::string& path, bool channels, const retime::ReadBoundary& boundary) {
    retime::Json j;
    {
        py::gil_scoped_release unlocked;
        std::vector<retime::Problem> problems;
        const retime::Document doc = retime::readDocument(path, boundary, &problems);
        retime::DocumentFacts facts;
        try {
            facts = retime::inspectDocument(doc, {}, problems);
        } catch (const retime::InputError& e) {
            throw retime::Error(retime::ExitCode::BadInput, path, e.what());
        }
        j = retime::toJson(facts, channels);
        for (retime::Json& p : j["problems"]) {
            p["message"] = inKeywords(p["message"].get<std::string>());
            if (p["fix"].is_string()) p["fix"] = keywordOf(p["fix"].get<std::string>());
        }
        j["file"] = path;
    }
    return jsonToPython(j);
}

PyObject* newError(const char* name, PyObject* base, const char* doc) {
    PyObject* type = PyErr_NewExceptionWithDoc(name, doc, base, nullptr);
    if (!type) throw py::error_already_set();
    return type;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
    m.doc() = "gltf-retime's library for Python (use the gltf_retime package, which checks the keywords)";
    m.attr("version") = RETIME_VERSION;

    types.error = newError("gltf_retime.Error", PyExc_Exception,
                           "A file could not be retimed or converted; .code is the CLI's exit code, .path the file it is about.");
    types.usage = newError("gltf_retime.UsageError", types.error, "Options that do not fit (the CLI's exit 2).");
    types.gate = newError("gltf_retime.GateFailed", types.error,
                          "A deviation passed max_error or max_vertex_error (exit 3): nothing was written; .report says what was measured.");
    types.input = newError("gltf_retime.InputError", types.error, "The input is missing, unreadable or not a glTF the tool can honour (exit 4).");
    types.output = newError("gltf_retime.OutputError", types.error, "The output could not be written (exit 5).");
    m.attr("Error") = py::handle(types.error);
    m.attr("UsageError") = py::handle(types.usage);
    m.attr("GateFailed") = py::handle(types.gate);
    m.attr("InputError") = py::handle(types.input);
    m.attr("OutputError") = py::handle(types.output);
    py::register_exception_translator(translate);

    py::class_<retime::JobOptions>(m, "JobOptions", "retime::JobOptions, filled by gltf_retime's keywords")
        .def(py::init<>())
        .def_readwrite("retime", &retime::JobOptions::retime)
        .def_readwrite("animations", &retime::JobOptions::animations)
        .def_readwrite("measure", &retime::JobOptions::measure)
        .def_readwrite("max_error", &retime::JobOptions::maxErrorDegrees)
        .def_readwrite("max_weight_error", &retime::JobOptions::maxWeightError)
        .def_readwrite("max_work", &retime::JobOptions::maxWork)
        .def_readwrite("in_place", &retime::JobOptions::inPlace)
        .def_readwrite("repair", &retime::JobOptions::repair)
        .def_readwrite("threads", &retime::JobOptions::threads)
        .def_readwrite("max_keys", &retime::JobOptions::maxKeys)
        // Values written as text, read by the parsers the CLI's flags use (retime/impl/option_text.hpp): a
        // refusal is the CLI's message with the keyword for the flag (UsageError).
        .def("set_fps", [](retime::JobOptions& j, const std::string& text) {
            j.timing.rate = retime::parseRateOption(text, "timing.rate");
        })
        .def("set_repair_times", [](retime::JobOptions& j, const std::string& text) {
            j.repairTimes = retime::parseRateOption(text, "repairTimes");
        })
        .def("set_trim", [](retime::JobOptions& j, const std::string& text) {
            const retime::TrimRange range = retime::parseTrimOption(text);
            j.timing.trimStart = range.start, j.timing.trimEnd = range.end;
        })
        .def("set_max_vertex_error", [](retime::JobOptions& j, const std::string& text) {
            const retime::VertexDistance bound = retime::parseMaxVertexError(text);
            j.maxVertexError = bound.value, j.maxVertexRelative = bound.relative;
        })
        .def("set_vertex_tolerance", [](retime::JobOptions& j, const std::string& text) {
            const retime::VertexDistance bound = retime::parseVertexTolerance(text);
            j.reduce.vertexTolerance = bound.value, j.reduce.vertexRelative = bound.relative;
            j.reduce.enabled = true;
        })
        .def("set_max_memory", [](retime::JobOptions& j, const std::string& text) {
            j.maxMemory = retime::parseByteCount(text, "maxMemory");
        })
        .def("set_max_resource_bytes", [](retime::JobOptions& j, const std::string& text) {
            j.read.maxResourceBytes = retime::parseByteCount(text, "read.maxResourceBytes");
        })
        .def_property("speed", [](const retime::JobOptions& j) { return j.timing.speed; },
                      [](retime::JobOptions& j, std::optional<double> v) { j.timing.speed = v; })
        .def_property("duration", [](const retime::JobOptions& j) { return j.timing.duration; },
                      [](retime::JobOptions& j, std::optional<double> v) { j.timing.duration = v; })
        .def_property("keep_trim_times", [](const retime::JobOptions& j) { return j.timing.keepTrimTimes; },
                      [](retime::JobOptions& j, bool v) { j.timing.keepTrimTimes = v; })
        .def_property("reduce", [](const retime::JobOptions& j) { return j.reduce.enabled; },
                      [](retime::JobOptions& j, bool v) { j.reduce.enabled = v; })
        .def_property("drop_rest_channels", [](const retime::JobOptions& j) { return j.reduce.dropRestChannels; },
                      [](retime::JobOptions& j, bool v) { j.reduce.dropRestChannels = v; })
        .def_property("quantize_bits", [](const retime::JobOptions& j) { return j.reduce.quantizeBits; },
                      [](retime::JobOptions& j, int v) { j.reduce.quantizeBits = v; })
        .def_property("meshopt", [](const retime::JobOptions& j) { return j.reduce.compression == retime::Compression::Meshopt; },
                      [](retime::JobOptions& j, bool v) { j.reduce.compression = v ? retime::Compression::Meshopt : retime::Compression::None; })
        // a tolerance given: it is checked on the output (a gate), as the CLI's --*-tolerance flags are
        .def("set_tolerance", [](retime::JobOptions& j, const std::string& kind, double value) {
            retime::ReduceOptions& r = j.reduce;
            if (kind == "rotation") r.tolerances.rotationDegrees = value, r.given.rotation = true;
            else if (kind == "translation") r.tolerances.translation = value, r.given.translation = true;
            else if (kind == "scale") r.tolerances.scale = value, r.given.scale = true;
            else if (kind == "weights") r.tolerances.weights = value, r.given.weights = true;
            else throw py::value_error("no tolerance '" + kind + "'");
            r.enabled = true;
        })
        .def("add_allowed_root", [](retime::JobOptions& j, const std::string& root) { j.read.allowRoots.push_back(root); })
        .def_property("strict", [](const retime::JobOptions& j) { return j.read.strict; },
                      [](retime::JobOptions& j, bool v) { j.read.strict = v; });

    py::class_<Report>(m, "Report", "What a run did to one file and how far the result strays from the source.")
        .def_property_readonly("written", [](const Report& r) { return r.file.written; }, "True when the output file was written")
        .def_property_readonly("input", [](const Report& r) { return r.file.input; })
        .def_property_readonly("output", [](const Report& r) { return r.file.output; })
        .def_property_readonly("max_rotation_deviation_degrees", &Report::maxRotationDegrees,
                               "the worst rotation deviation in degrees over the measured channels; None when none was measured")
        .def_property_readonly("max_vertex_deviation", &Report::maxVertexDeviation,
                               "the worst skinned-vertex deviation in scene units; None when no skin was measured")
        .def_property_readonly("max_node_displacement", &Report::maxNodeDisplacement,
                               "the worst prop (shell point) displacement in scene units; None when no prop was measured")
        .def_property_readonly("max_weight_deviation", &Report::maxWeightDeviation,
                               "the worst morph-weight deviation; None when no weights channel was measured")
        .def_property_readonly("keys_in", [](const Report& r) { return r.file.totals().keysIn; })
        .def_property_readonly("keys_out", [](const Report& r) { return r.file.totals().keysOut; })
        .def_property_readonly("animation_bytes_in", [](const Report& r) { return r.file.animationBytesIn; })
        .def_property_readonly("animation_bytes_out", [](const Report& r) { return r.file.animationBytesOut; })
        .def("to_dict", [](const Report& r) { return jsonToPython(retime::fileReportJson(r.file)); },
             "the file's entry of the CLI's --report JSON")
        .def("__repr__", [](const Report& r) {
            const auto rot = r.maxRotationDegrees();
            return "<gltf_retime.Report " + r.file.input + " -> " + (r.file.output.empty() ? "<memory>" : r.file.output) +
                   (r.file.written ? " written" : "") + (rot ? ", max rotation " + std::to_string(*rot) + " deg" : "") + ">";
        });

    m.def("run_file", &runFile, py::arg("src"), py::arg("dst"), py::arg("job"));
    m.def("run_bytes", &runBytes, py::arg("data"), py::arg("job"));
    m.def("inspect_file", [](const std::string& path, bool channels, const retime::JobOptions& job) { return inspectFile(path, channels, job.read); },
          py::arg("path"), py::arg("channels"), py::arg("job"));
}
