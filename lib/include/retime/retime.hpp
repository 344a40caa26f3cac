#pragma once
// gltf-retime's library in one include: read a glTF (from a path or from bytes), run a job on it in memory,
// write it (to a path or to bytes), and say what was done.
//
//   retime::Document doc = retime::readDocument(bytes);        // or readDocument("walk.glb")
//   retime::JobOptions job;
//   job.retime = true;
//   job.timing.rate = retime::parseFrameRate("30");
//   retime::FileReport report = retime::run(doc, job);         // throws retime::Error (GateError for a gate)
//   std::vector<std::byte> glb = retime::writeGlb(doc);        // or writeDocument(doc, "walk_30.glb")
//   double worst = report.totals().maxRotationDegrees;
//
// processFile (pipeline.hpp) is read + run + write for paths; runBatch (batch.hpp) runs many files.
#include "retime/batch.hpp"
#include "retime/error.hpp"
#include "retime/gltf_read.hpp"
#include "retime/gltf_write.hpp"
#include "retime/inspect.hpp"
#include "retime/pipeline.hpp"
#include "retime/plot.hpp"
#include "retime/preview.hpp"
#include "retime/impl/rate.hpp"
#include "retime/report.hpp"
#include "retime/boundary.hpp"
#include "retime/format.hpp"
// Three internals the command line uses besides, which no public header of their stage declares yet
// (cli/ includes public headers only): the JSON text of reports (dumpJson), the memory policy, and option
// values parsed from their text (which the Python module parses the same way).
#include "retime/impl/json_text.hpp"
#include "retime/impl/memory.hpp"
#include "retime/impl/option_text.hpp"
