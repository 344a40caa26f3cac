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
#include "retime/resample.hpp"

namespace retime {

struct PreviewFile {
    std::string label;
    std::string glb;  // the file's bytes as one GLB (glbBytes)
};

// A skin's figure from the report, printed beside the player's own of the current frame.
struct PreviewSkin {
    int animation = 0, skin = 0;
    std::string name;
    double max = 0, diagonal = 0, atTime = 0;
};

struct PreviewData {
    std::vector<PreviewFile> files;  // the source, then the output (optional)
    std::vector<TimeMap> maps;       // per animation, output time -> source time (identity when missing)
    std::vector<PreviewSkin> skins;
    int animation = 0;  // shown first
};

// The minified player script (three.js, GLTFLoader, the Draco decoder and the player), inlined in pages.
std::string_view playerScript();

// The player's element: a <div class="retime-player"> holding its data; the script mounts every such
// element of a page (inside a closed <details>, when it is opened).
std::string playerElement(const PreviewData& data);
// The player's style rules, for a page's <style>.
std::string playerStyle();

// A whole page: the player and its script.
std::string previewPage(const std::string& title, const PreviewData& data);

// A document as a PreviewFile.
PreviewFile previewFile(const Document& doc, const std::string& label);

}  // namespace retime
