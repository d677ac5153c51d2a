// Image outputs of a run: a multi-layer OpenEXR with everything per pixel (colour,
// depth, triangle id, normal and named scalar layers such as per-pixel reads or
// cycles), and 8-bit PNG previews (tone-mapped colour, false-colour scalar layer).
// All files are written atomically (see AtomicFile.h).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace grug {

constexpr uint32_t kMissPrimId = 0xFFFFFFFFu; // primId of a pixel whose ray hit nothing

// A frame of per-pixel layers, row-major, y = 0 is the TOP row (as in EXR and PNG).
// An empty layer vector means "not present": writeExr skips it and readExr leaves it
// empty when the file has no such channel.
struct FrameLayers {
    int width = 0, height = 0;
    std::vector<float> color;     // 3 floats per pixel, linear RGB
    std::vector<float> depth;     // hit t, +inf for a miss
    std::vector<uint32_t> primId; // triangle index; kMissPrimId for a miss
    std::vector<float> normal;    // 3 floats per pixel
    // Named scalar float layers such as "reads_kd", "reads_grug", "cycles": stored as
    // EXR channels "<name>.Y". Names must be unique, non-empty and not "normal"
    // (whose "normal.Y" is the normal's y component).
    std::vector<std::pair<std::string, std::vector<float>>> scalars;

    // Allocates color/depth/primId/normal for w x h pixels (primId to miss, depth to
    // +inf, the rest to 0). Existing scalar layers are kept by name and zeroed.
    void resize(int w, int h);
    size_t pixelCount() const { return size_t(width > 0 ? width : 0) * size_t(height > 0 ? height : 0); }
    // The scalar layer `name`, zero-filled to pixelCount() when it is new.
    std::vector<float>& addScalar(const std::string& name);
    // The scalar layer `name`, or nullptr.
    const std::vector<float>* findScalar(const std::string& name) const;
};

// Multi-channel single-part scanline EXR, ZIP compression, every channel FLOAT except
// primid.id (UINT) so that the values round-trip exactly: R,G,B, depth.Z, primid.id,
// normal.X/Y/Z and "<name>.Y" per scalar layer. The scalar layer order is kept in the
// header attribute "grugScalarLayers". Throws InputError naming the path on I/O
// failure; a layer of the wrong size is a bug (GRUG_CHECK).
void writeExr(const std::string& path, const FrameLayers& f);

// Reads back the channels writeExr writes (from any EXR: channels it does not know
// are ignored; a colour or normal with some components missing has them as 0).
// Throws InputError naming the path when the file cannot be read.
FrameLayers readExr(const std::string& path);

// PNG false-colour preview of one scalar layer (8-bit RGB, viridis, no legend).
// Values are scaled from 0 to falseColorMax(values, maxValue); values at or above
// it get the top colour, negative values the bottom one, NaN is black.
void writePngFalseColor(const std::string& path, int width, int height, const std::vector<float>& values,
                        float maxValue = 0.0f);

// PNG of the colour layer with a simple tone map: clamp to [0, 1] + sRGB transfer curve.
void writePngColor(const std::string& path, const FrameLayers& f);

// The value that maps to the top of the colormap: maxValue when it is finite and > 0,
// else the 99th percentile (nearest rank) of the finite values, else 1 when that is
// not > 0 (all zero, all negative, none finite) so that nothing divides by zero.
// Exposed so that reports can print the scale next to the preview.
float falseColorMax(const std::vector<float>& values, float maxValue = 0.0f);

// The 8-bit RGB pixels (3 bytes per value, in order) the two PNG writers store.
std::vector<uint8_t> falseColorPixels(const std::vector<float>& values, float maxValue = 0.0f);
std::vector<uint8_t> toneMappedPixels(const FrameLayers& f);

} // namespace grug
