// The skinned meshes a GLTFLoader result draws, grouped by the glTF skin they use, in traversal order
// (the order of a mesh's primitives): the order in which the tool's report numbers a skin's vertices.
// Shared by the preview player and the three.js playback test; it imports nothing.
export function skinnedMeshesBySkin(gltf, scene) {
  const skins = new Map();
  scene.traverse((object) => {
    if (!object.isSkinnedMesh) return;
    let node = object, assoc;
    while (node && !((assoc = gltf.parser.associations.get(node)) && assoc.nodes !== undefined)) node = node.parent;
    const nodeIndex = assoc ? assoc.nodes : -1;
    const skin = nodeIndex >= 0 && gltf.parser.json.nodes[nodeIndex].skin !== undefined ? gltf.parser.json.nodes[nodeIndex].skin : -1;
    if (!skins.has(skin)) skins.set(skin, { skin, name: skin >= 0 ? gltf.parser.json.skins[skin].name || '' : '', meshes: [] });
    skins.get(skin).meshes.push(object);
  });
  return skins;
}

// The skinned meshes grouped by the glTF node that holds them (a node's primitives, in order): how the
// tool's report measures a skin, one figure per skinned mesh node, its vertices numbered over that node's
// primitives.
export function skinnedMeshesByNode(gltf, scene) {
  const nodes = new Map();
  scene.traverse((object) => {
    if (!object.isSkinnedMesh) return;
    let node = object, assoc;
    while (node && !((assoc = gltf.parser.associations.get(node)) && assoc.nodes !== undefined)) node = node.parent;
    const nodeIndex = assoc ? assoc.nodes : -1;
    const skin = nodeIndex >= 0 && gltf.parser.json.nodes[nodeIndex].skin !== undefined ? gltf.parser.json.nodes[nodeIndex].skin : -1;
    if (!nodes.has(nodeIndex)) nodes.set(nodeIndex, { node: nodeIndex, skin, name: skin >= 0 ? gltf.parser.json.skins[skin].name || '' : '', meshes: [] });
    nodes.get(nodeIndex).meshes.push(object);
  });
  return nodes;
}
