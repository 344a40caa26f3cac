#pragma once
// The preview player: one self-contained HTML file that plays a source and its output side by side in
// WebGL (three.js, bundled at build time from viewer/ and compiled into the library), skinned meshes and
// skeletons drawn, with a time scrubber, play/pause, speed, an overlay toggle, and the worst vertex of
// each frame marked with the per-skin vertex deviation printed below. The files are embedded as base64
// GLBs, so the page plays from file:// with no network.
#include <string>
#include <string_view>
#include <vector>

#include "retime/document.hpp"
#include "retime/impl/resample.hpp"

namespace retime {

struct PreviewFile {
    std::string label;
    std::string glb;  // the file's bytes as one GLB (glbBytes)
};

// A skin's figure from the report (one per skinned mesh node, as SkinDeviation), printed beside the
// player's own of the current frame.
struct PreviewSkin {
    int animation = 0, skin = 0, node = -1;
    std::string name;
    double max = 0, diagonal = 0, atTime = 0;
};

// The size of a skinned mesh node's skin: what the player divides its vertex deviation by for "% of the
// skin", the report's own (previewSkinSizes).
struct PreviewSkinSize {
    int node = -1, skin = -1;
    double diagonal = 0;
};

struct PreviewData {
    std::vector<PreviewFile> files;  // the source, then the output (optional)
    std::vector<TimeMap> maps;       // per animation, output time -> source time (identity when missing)
    std::vector<PreviewSkin> skins;
    std::vector<PreviewSkinSize> skinSizes;  // of the source; the player prints no % for a mesh without one
    int animation = 0;                       // shown first
};

// Per skinned mesh node of the source, the diagonal of its skinned rest pose's bounding box: the skin
// size the report's relative figures and --max-vertex-error N% use (SkinnedMesh::diagonal, decodeSkins),
// not the stored POSITION box, which a mesh in centimetres under a x0.01 skin makes 100 times larger.
// Empty when the file's skinning data cannot be measured (decodeSkins refuses it): the player still plays.
std::vector<PreviewSkinSize> previewSkinSizes(const Document& source);

// The minified player script (three.js, GLTFLoader, the Draco decoder and the player), inlined in pages.
std::string_view playerScript();

// The player's element: a <div class="retime-player"> holding its data; the script mounts every such
// element of a page (inside a closed <details>, when it is opened).
std::string playerElement(const PreviewData& data);
// The player's style rules, for a page's <style>.
std::string playerStyle();

// A whole page: the player and its script.
std::string previewPage(const std::string& title, const PreviewData& data);

// A document as a PreviewFile; what writing it as a GLB warns of (a missing image) goes to `warnings`.
PreviewFile previewFile(const Document& doc, const std::string& label, std::vector<std::string>* warnings = nullptr);

}  // namespace retime
