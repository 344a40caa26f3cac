#include "measure/measure.hpp"

#include <algorithm>

namespace retime {

const Rig& MeasureScene::rig() {
    if (!rig_) rig_ = rigOf(doc_);
    return *rig_;
}

const Skins& MeasureScene::skins() {
    if (!skins_) skins_ = decodeSkins(doc_);
    return *skins_;
}

const std::vector<double>& MeasureScene::shells() {
    if (shells_.empty())
        for (const RestNode& n : rig().nodes) shells_.push_back(std::max(1.0, meshRadius(doc_, n.mesh)));
    return shells_;
}

const RigidMesh& MeasureScene::rigidMesh(int mesh) {
    auto it = rigidMeshes_.find(mesh);
    if (it == rigidMeshes_.end()) it = rigidMeshes_.emplace(mesh, decodeRigidMesh(doc_, mesh)).first;
    return it->second;
}

}  // namespace retime
