// One Draco mesh decoded into a three.js BufferGeometry, on the calling thread: what GLTFLoader asks of a
// DRACOLoader's decodeDracoFile(). Shared by the preview player (a page opened from file://, where
// DRACOLoader's workers cannot fetch their decoder) and the three.js playback test (Node.js has no
// workers of that kind). `THREE` and the decoder module are passed in, so the file imports nothing.
const arrays = { Float32Array, Int8Array, Int16Array, Int32Array, Uint8Array, Uint16Array, Uint32Array };

export function decodeDracoGeometry(THREE, draco, buffer, attributeIDs, attributeTypes) {
  const dataTypes = {
    Float32Array: draco.DT_FLOAT32, Int8Array: draco.DT_INT8, Int16Array: draco.DT_INT16, Int32Array: draco.DT_INT32,
    Uint8Array: draco.DT_UINT8, Uint16Array: draco.DT_UINT16, Uint32Array: draco.DT_UINT32,
  };
  const decoder = new draco.Decoder();
  const mesh = new draco.Mesh();
  try {
    const data = new Int8Array(buffer);
    const status = decoder.DecodeArrayToMesh(data, data.byteLength, mesh);
    if (!status.ok() || mesh.ptr === 0) throw new Error('Draco: ' + status.error_msg());
    const geometry = new THREE.BufferGeometry();
    const indexCount = mesh.num_faces() * 3;
    let ptr = draco._malloc(indexCount * 4);
    decoder.GetTrianglesUInt32Array(mesh, indexCount * 4, ptr);
    geometry.setIndex(new THREE.BufferAttribute(new Uint32Array(draco.HEAPU32.buffer, ptr, indexCount).slice(), 1));
    draco._free(ptr);
    for (const name of Object.keys(attributeIDs || {})) {
      const attribute = decoder.GetAttributeByUniqueId(mesh, attributeIDs[name]);
      const Type = arrays[(attributeTypes || {})[name]] || Float32Array;
      const width = attribute.num_components(), count = mesh.num_points() * width, bytes = count * Type.BYTES_PER_ELEMENT;
      ptr = draco._malloc(bytes);
      decoder.GetAttributeDataArrayForAllPoints(mesh, attribute, dataTypes[Type.name], bytes, ptr);
      geometry.setAttribute(name, new THREE.BufferAttribute(new Type(draco.HEAPU8.buffer, ptr, count).slice(), width));
      draco._free(ptr);
    }
    return geometry;
  } finally {
    draco.destroy(mesh);
    draco.destroy(decoder);
  }
}
