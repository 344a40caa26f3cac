#include "retime/preview.hpp"

#include "report/html_escape.hpp"

#include <cmath>

#include "retime/error.hpp"
#include "retime/gltf_write.hpp"
#include "retime/impl/skin.hpp"
#include "boundary/uri.hpp"

namespace retime {

namespace {

std::string esc(const std::string& s) { return escapeHtml(s); }

// JSON inside a <script> element: '<' escaped, so no "</script" or "<!--" can end it early.
std::string scriptSafe(const Json& j) {
    const std::string text = j.dump(-1, ' ', false, Json::error_handler_t::replace);
    std::string o;
    o.reserve(text.size());
    for (char c : text) {
        if (c == '<') o += "\\u003c";
        else o += c;
    }
    return o;
}

double finite(double v) { return std::isfinite(v) ? v : 0.0; }

}  // namespace

std::string playerElement(const PreviewData& data) {
    Json j = Json::object();
    Json files = Json::array();
    for (const PreviewFile& f : data.files)
        files.push_back({{"label", f.label},
                         {"glb", encodeBase64(reinterpret_cast<const std::uint8_t*>(f.glb.data()), f.glb.size())}});
    j["files"] = std::move(files);
    Json maps = Json::array();
    for (const TimeMap& m : data.maps) maps.push_back({{"shift", finite(m.shift)}, {"speed", finite(m.speed)}});
    j["maps"] = std::move(maps);
    Json skins = Json::array();
    for (const PreviewSkin& s : data.skins)
        skins.push_back({{"animation", s.animation},
                         {"skin", s.skin},
                         {"node", s.node},
                         {"name", s.name},
                         {"max", finite(s.max)},
                         {"diagonal", finite(s.diagonal)},
                         {"atTime", finite(s.atTime)}});
    j["skins"] = std::move(skins);
    Json sizes = Json::array();
    for (const PreviewSkinSize& s : data.skinSizes)
        sizes.push_back({{"node", s.node}, {"skin", s.skin}, {"diagonal", finite(s.diagonal)}});
    j["skinSizes"] = std::move(sizes);
    j["animation"] = data.animation;
    return "<div class=\"retime-player\"><p class=\"retime-status\">The player needs JavaScript and WebGL.</p>"
           "<script type=\"application/json\" class=\"retime-preview-data\">" +
           scriptSafe(j) + "</script></div>\n";
}

std::string playerStyle() {
    return ".retime-player{margin:8px 0 16px}.retime-view{position:relative;width:100%}"
           ".retime-canvas{display:block;border:1px solid #ccc;background:#f4f4f4}"
           ".retime-label{position:absolute;top:6px;font:13px sans-serif;background:rgba(255,255,255,.8);padding:1px "
           "4px}"
           ".retime-label.left{left:6px}.retime-label.right{left:calc(50% + 6px)}"
           ".retime-controls{display:flex;flex-wrap:wrap;gap:10px;align-items:center;margin:6px 0}"
           ".retime-time{flex:1 1 240px}.retime-deviation{white-space:pre-line;font:13px monospace}";
}

std::string previewPage(const std::string& title, const PreviewData& data) {
    std::string page = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + esc(title) +
                       "</title>\n<meta name=\"viewport\" content=\"width=device-width, "
                       "initial-scale=1\">\n<style>body{font-family:sans-serif;margin:16px;color:#222}" +
                       playerStyle() + "</style></head>\n<body>\n<h1>" + esc(title) + "</h1>\n" + playerElement(data) +
                       "<script>";
    const std::string_view script = playerScript();
    page.reserve(page.size() + script.size() + 32);
    page.append(script);
    page += "</script>\n</body></html>\n";
    return page;
}

std::vector<PreviewSkinSize> previewSkinSizes(const Document& source) {
    std::vector<PreviewSkinSize> sizes;
    try {
        for (const SkinnedMesh& m : decodeSkins(source).meshes) sizes.push_back({m.node, m.skin, m.diagonal});
    } catch (const InputError&) {
        sizes.clear();  // a file the report would refuse to measure: no skin size to show
    }
    return sizes;
}

PreviewFile previewFile(const Document& doc, const std::string& label, std::vector<std::string>* warnings) {
    return {label, glbBytes(doc, warnings)};
}

}  // namespace retime
