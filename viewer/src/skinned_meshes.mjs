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
