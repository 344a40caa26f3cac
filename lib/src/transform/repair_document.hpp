#pragma once
// What converters get wrong outside the animations, found (for inspect) and repaired (for `repair`), in
// the document before anything is measured, so that source and output play through the repaired rig:
// - skin weights that do not sum to 1 (glTF requires it; GLTFLoader normalizes them on load), normalized
//   per vertex as the loader does (loadedSkinWeights), an integer accessor's to an exact sum of N units;
// - inverse bind matrices whose last row is not exactly (0, 0, 0, 1), given that row;
// - animated nodes that have a `matrix` (glTF forbids animating one), given its translation, rotation and
//   scale as three.js decomposes it (Matrix4.decompose), which is what a player animates.
// Repaired data is written into a new buffer the accessors are pointed at; the bytes read stay as they were.
#include <string>
#include <vector>

#include "retime/impl/decode.hpp"
#include "retime/document.hpp"

namespace retime {

// The rule the validator applies to one vertex's weights: summed in float32 over the non-zero, non-negative
// ones, the sum lies within 2e-7 per such weight of 1.
bool weightsSumToOne(const float* weights, std::size_t count);

struct DocumentProblem {
    std::string code;     // the glTF-Validator's code for it
    std::string pointer;  // JSON pointer to the object
    std::string message;  // one line, naming the object
    bool repairable = false;
};

// Every such problem, in the order meshes, skins, nodes. Data that cannot be read is left to the commands
// that read it (it is not a problem of this kind).
std::vector<DocumentProblem> documentProblems(const Document& doc);

// Repairs them in place and says what it changed (Repairs' document fields), and what it could not:
// weights in Draco-compressed primitives are counted in `unrepairedWeights`.
Repairs repairDocument(Document& doc);

}  // namespace retime
