// glTF 2.0 loader (.gltf and .glb): turns a file into grug::Scene, in world space.
// tinygltf stays behind this header; nothing downstream sees it.
//
// Global triangle order (every hit, image and stat refers to triangles by this index):
//   1. the root nodes of the default scene (model.scene, or scene 0 when unset; with no
//      scenes at all, every node that is nobody's child, in node-index order), in order;
//   2. depth-first pre-order below each root: a node, then its children in array order;
//   3. for each node with a mesh, that mesh's primitives in array order (a mesh used by
//      several nodes is emitted again for each of them: instancing is flattened);
//   4. within a primitive, triangles in index order (triangle i uses indices 3i..3i+2).
// Vertices are emitted in the same order, one block per (node, primitive): the whole
// POSITION accessor, transformed.
//
// Choices (the glTF spec leaves these to the loader):
// - Node transforms: `matrix` when present, else T * R * S (quaternion x,y,z,w,
//   normalised); world = parent * child. Composition and vertex transforms run in double;
//   results are stored as float.
// - A node whose world transform has a negative determinant mirrors the mesh; the spec
//   then flips the front-face winding, so we swap two vertices of each such triangle and
//   every stored triangle is counter-clockwise seen from its front.
// - Normals are transformed by the cofactor matrix (inverse-transpose up to scale, but
//   defined for singular transforms) and normalised; zero-length normals stay zero.
//   If some emitted primitives lack NORMAL, normals are dropped for the whole scene
//   (Scene::normals empty) and a warning says so: a half-filled array would be a lie,
//   and consumers already fall back to the geometric normal when there are none.
// - Modes: TRIANGLES (4, or unset) are loaded; TRIANGLE_STRIP and TRIANGLE_FAN are
//   triangulated per the spec's formulas (degenerate stitching triangles are kept, so
//   counts match the index data); POINTS and LINE* primitives are skipped with a
//   warning naming the mesh and primitive. A trailing partial triangle is dropped with
//   a warning.
// - Materials: Scene::materials[i] is model material i (all of them, used or not), with
//   the glTF defaults where a property is absent (metallic 1, roughness 1, baseColor 1).
//   Primitives without a material share one appended "default" material with the same
//   glTF defaults; it is also appended when the file has no materials at all.
// - Cameras: one Scene camera per (node, camera) reached by the walk, in walk order;
//   eye = node origin, forward = node -Z, up = node +Y orthonormalised. cameras[0] is
//   the selected one: LoadOptions::cameraName picks it by name (glTF camera name, else
//   node name), empty picks the first. Orthographic cameras are skipped with a warning.
// - Lights: KHR_lights_punctual, one Scene light per (node, light) reached by the walk;
//   position = node origin, direction = node -Z. Lights no walked node uses are ignored
//   with a warning.
// - Accessors: byteOffset/byteStride honoured and bounds-checked here (tinygltf 2.7 does
//   not). Sparse accessors and accessors without a bufferView are refused.
// - Size cap: at most 2^28 vertices and 2^28 triangles after flattening instances.
// - Files may only reference buffers and images inside the scene file's folder (after
//   resolving "..", symlinks); data: URIs are fine. Image pixels are never decoded.
//
// Every failure throws InputError whose message starts with the file path.
#pragma once

#include <string>

#include "geometry/Scene.h"

namespace grug {

struct LoadOptions {
    std::string cameraName; // empty: the first camera in walk order
};

Scene loadGltf(const std::string& path, const LoadOptions& opt = {});

} // namespace grug
