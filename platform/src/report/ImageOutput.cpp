// Image outputs: multi-layer OpenEXR (OpenEXR C++ API) and PNG previews (libpng),
// all written atomically. libpng reports errors by longjmp; the setjmp lives in one
// small function with no C++ objects, so nothing is skipped and every failure
// becomes an InputError.
#include "ImageOutput.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <set>

#include <Imath/ImathBox.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringVectorAttribute.h>
#include <png.h>

#include "AtomicFile.h"
#include "geometry/Error.h"

namespace grug {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
const char* const kScalarOrderAttr = "grugScalarLayers";

// matplotlib's viridis (CC0, van der Walt & Smith), its 256 entries rounded to 8 bits.
// Perceptually uniform and readable in greyscale and by most colour-blind viewers.
const uint8_t kViridis[256 * 3] = {
    68,  1,   84,  68,  2,   86,  69,  4,   87,  69,  5,   89,  70,  7,   90,  70,  8,   92,  70,  10,  93,  70,  11,
    94,  71,  13,  96,  71,  14,  97,  71,  16,  99,  71,  17,  100, 71,  19,  101, 72,  20,  103, 72,  22,  104, 72,
    23,  105, 72,  24,  106, 72,  26,  108, 72,  27,  109, 72,  28,  110, 72,  29,  111, 72,  31,  112, 72,  32,  113,
    72,  33,  115, 72,  35,  116, 72,  36,  117, 72,  37,  118, 72,  38,  119, 72,  40,  120, 72,  41,  121, 71,  42,
    122, 71,  44,  122, 71,  45,  123, 71,  46,  124, 71,  47,  125, 70,  48,  126, 70,  50,  126, 70,  51,  127, 70,
    52,  128, 69,  53,  129, 69,  55,  129, 69,  56,  130, 68,  57,  131, 68,  58,  131, 68,  59,  132, 67,  61,  132,
    67,  62,  133, 66,  63,  133, 66,  64,  134, 66,  65,  134, 65,  66,  135, 65,  68,  135, 64,  69,  136, 64,  70,
    136, 63,  71,  136, 63,  72,  137, 62,  73,  137, 62,  74,  137, 62,  76,  138, 61,  77,  138, 61,  78,  138, 60,
    79,  138, 60,  80,  139, 59,  81,  139, 59,  82,  139, 58,  83,  139, 58,  84,  140, 57,  85,  140, 57,  86,  140,
    56,  88,  140, 56,  89,  140, 55,  90,  140, 55,  91,  141, 54,  92,  141, 54,  93,  141, 53,  94,  141, 53,  95,
    141, 52,  96,  141, 52,  97,  141, 51,  98,  141, 51,  99,  141, 50,  100, 142, 50,  101, 142, 49,  102, 142, 49,
    103, 142, 49,  104, 142, 48,  105, 142, 48,  106, 142, 47,  107, 142, 47,  108, 142, 46,  109, 142, 46,  110, 142,
    46,  111, 142, 45,  112, 142, 45,  113, 142, 44,  113, 142, 44,  114, 142, 44,  115, 142, 43,  116, 142, 43,  117,
    142, 42,  118, 142, 42,  119, 142, 42,  120, 142, 41,  121, 142, 41,  122, 142, 41,  123, 142, 40,  124, 142, 40,
    125, 142, 39,  126, 142, 39,  127, 142, 39,  128, 142, 38,  129, 142, 38,  130, 142, 38,  130, 142, 37,  131, 142,
    37,  132, 142, 37,  133, 142, 36,  134, 142, 36,  135, 142, 35,  136, 142, 35,  137, 142, 35,  138, 141, 34,  139,
    141, 34,  140, 141, 34,  141, 141, 33,  142, 141, 33,  143, 141, 33,  144, 141, 33,  145, 140, 32,  146, 140, 32,
    146, 140, 32,  147, 140, 31,  148, 140, 31,  149, 139, 31,  150, 139, 31,  151, 139, 31,  152, 139, 31,  153, 138,
    31,  154, 138, 30,  155, 138, 30,  156, 137, 30,  157, 137, 31,  158, 137, 31,  159, 136, 31,  160, 136, 31,  161,
    136, 31,  161, 135, 31,  162, 135, 32,  163, 134, 32,  164, 134, 33,  165, 133, 33,  166, 133, 34,  167, 133, 34,
    168, 132, 35,  169, 131, 36,  170, 131, 37,  171, 130, 37,  172, 130, 38,  173, 129, 39,  173, 129, 40,  174, 128,
    41,  175, 127, 42,  176, 127, 44,  177, 126, 45,  178, 125, 46,  179, 124, 47,  180, 124, 49,  181, 123, 50,  182,
    122, 52,  182, 121, 53,  183, 121, 55,  184, 120, 56,  185, 119, 58,  186, 118, 59,  187, 117, 61,  188, 116, 63,
    188, 115, 64,  189, 114, 66,  190, 113, 68,  191, 112, 70,  192, 111, 72,  193, 110, 74,  193, 109, 76,  194, 108,
    78,  195, 107, 80,  196, 106, 82,  197, 105, 84,  197, 104, 86,  198, 103, 88,  199, 101, 90,  200, 100, 92,  200,
    99,  94,  201, 98,  96,  202, 96,  99,  203, 95,  101, 203, 94,  103, 204, 92,  105, 205, 91,  108, 205, 90,  110,
    206, 88,  112, 207, 87,  115, 208, 86,  117, 208, 84,  119, 209, 83,  122, 209, 81,  124, 210, 80,  127, 211, 78,
    129, 211, 77,  132, 212, 75,  134, 213, 73,  137, 213, 72,  139, 214, 70,  142, 214, 69,  144, 215, 67,  147, 215,
    65,  149, 216, 64,  152, 216, 62,  155, 217, 60,  157, 217, 59,  160, 218, 57,  162, 218, 55,  165, 219, 54,  168,
    219, 52,  170, 220, 50,  173, 220, 48,  176, 221, 47,  178, 221, 45,  181, 222, 43,  184, 222, 41,  186, 222, 40,
    189, 223, 38,  192, 223, 37,  194, 223, 35,  197, 224, 33,  200, 224, 32,  202, 225, 31,  205, 225, 29,  208, 225,
    28,  210, 226, 27,  213, 226, 26,  216, 226, 25,  218, 227, 25,  221, 227, 24,  223, 227, 24,  226, 228, 24,  229,
    228, 25,  231, 228, 25,  234, 229, 26,  236, 229, 27,  239, 229, 28,  241, 229, 29,  244, 230, 30,  246, 230, 32,
    248, 230, 33,  251, 231, 35,  253, 231, 37,
};

std::string sizeText(int w, int h)
{
    return std::to_string(w) + "x" + std::to_string(h);
}

void requireImageSize(const char* kind, const std::string& path, int w, int h)
{
    if (w <= 0 || h <= 0)
        throw InputError(std::string("cannot write ") + kind + " " + path + ": empty image " + sizeText(w, h));
}

void checkLayerSize(const char* layer, size_t have, size_t perPixel, const FrameLayers& f)
{
    GRUG_CHECK(have == 0 || have == perPixel * f.pixelCount(),
               "layer '" << layer << "' has " << have << " values, expected " << perPixel << " per pixel of a "
                         << sizeText(f.width, f.height) << " frame");
}

// ---------------------------------------------------------------------- PNG

// What the libpng callbacks report back; plain data, because libpng longjmps over it.
struct PngSink {
    std::string* bytes = nullptr;
    char message[256] = "unknown libpng error";
};

void onPngError(png_structp png, png_const_charp msg)
{
    if (auto* sink = static_cast<PngSink*>(png_get_error_ptr(png)))
        std::snprintf(sink->message, sizeof sink->message, "%s", msg ? msg : "unknown libpng error");
    png_longjmp(png, 1);
}

void onPngWarning(png_structp, png_const_charp) {}

void onPngWrite(png_structp png, png_bytep data, png_size_t length)
{
    // An exception must not unwind through libpng's C frames: turn it into png_error,
    // called after the handler has finished so that no exception object is abandoned.
    bool ok = true;
    try {
        static_cast<PngSink*>(png_get_io_ptr(png))->bytes->append(reinterpret_cast<const char*>(data), length);
    } catch (...) {
        ok = false;
    }
    if (!ok) png_error(png, "out of memory while encoding");
}

void onPngFlush(png_structp) {}

// The only setjmp. Nothing here has a destructor, and nothing modified after setjmp
// is read after a longjmp, so the jump is well defined.
bool encodeRows(png_structp png, png_infop info, const uint8_t* rgb, int w, int h)
{
    if (setjmp(png_jmpbuf(png))) return false;
    png_set_IHDR(png, info, png_uint_32(w), png_uint_32(h), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL); // both previews are sRGB-encoded
    png_write_info(png, info);
    const size_t rowBytes = size_t(w) * 3;
    for (int y = 0; y < h; ++y) png_write_row(png, rgb + size_t(y) * rowBytes);
    png_write_end(png, nullptr);
    return true;
}

// Encodes in memory so that the file itself goes through writeFileAtomic.
void writePngRgb8(const std::string& path, const std::vector<uint8_t>& rgb, int w, int h)
{
    GRUG_CHECK(rgb.size() == size_t(w) * size_t(h) * 3, "PNG pixel buffer has the wrong size");
    std::string bytes;
    PngSink sink;
    sink.bytes = &bytes;
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, onPngError, onPngWarning);
    if (!png) throw InputError("cannot write PNG " + path + ": libpng initialisation failed");
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, nullptr);
        throw InputError("cannot write PNG " + path + ": libpng initialisation failed");
    }
    png_set_write_fn(png, &sink, onPngWrite, onPngFlush);
    const bool ok = encodeRows(png, info, rgb.data(), w, h);
    png_destroy_write_struct(&png, &info);
    if (!ok) throw InputError("cannot write PNG " + path + ": " + sink.message);
    writeFileAtomic(path, bytes);
}

uint8_t toByte(float v01)
{
    return uint8_t(std::lround(std::clamp(v01, 0.0f, 1.0f) * 255.0f));
}

float srgbEncode(float linear)
{
    if (!(linear > 0.0f)) return 0.0f; // also NaN
    if (linear >= 1.0f) return 1.0f;
    return linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

} // namespace

// ---------------------------------------------------------------------- FrameLayers

void FrameLayers::resize(int w, int h)
{
    GRUG_CHECK(w >= 0 && h >= 0, "negative frame size " << sizeText(w, h));
    width = w;
    height = h;
    const size_t n = pixelCount();
    color.assign(3 * n, 0.0f);
    depth.assign(n, kInf);
    primId.assign(n, kMissPrimId);
    normal.assign(3 * n, 0.0f);
    for (auto& layer : scalars) layer.second.assign(n, 0.0f);
}

std::vector<float>& FrameLayers::addScalar(const std::string& name)
{
    for (auto& layer : scalars)
        if (layer.first == name) return layer.second;
    scalars.emplace_back(name, std::vector<float>(pixelCount(), 0.0f));
    return scalars.back().second;
}

const std::vector<float>* FrameLayers::findScalar(const std::string& name) const
{
    for (const auto& layer : scalars)
        if (layer.first == name) return &layer.second;
    return nullptr;
}

// ---------------------------------------------------------------------- EXR

void writeExr(const std::string& path, const FrameLayers& f)
{
    requireImageSize("EXR", path, f.width, f.height);
    checkLayerSize("color", f.color.size(), 3, f);
    checkLayerSize("depth", f.depth.size(), 1, f);
    checkLayerSize("primId", f.primId.size(), 1, f);
    checkLayerSize("normal", f.normal.size(), 3, f);

    const Imath::Box2i window(Imath::V2i(0, 0), Imath::V2i(f.width - 1, f.height - 1));
    Imf::Header header(f.width, f.height); // INCREASING_Y: the first scanline is the top row
    header.compression() = Imf::ZIP_COMPRESSION;
    Imf::FrameBuffer frame;
    // OpenEXR only reads through the slices, so the const_cast inside Slice::Make is safe.
    auto add = [&](const std::string& name, Imf::PixelType type, const void* base, size_t stride) {
        GRUG_CHECK(!header.channels().findChannel(name), "EXR channel '" << name << "' written twice");
        header.channels().insert(name, Imf::Channel(type));
        frame.insert(name, Imf::Slice::Make(type, base, window, stride));
    };
    if (!f.color.empty()) {
        add("R", Imf::FLOAT, f.color.data() + 0, 3 * sizeof(float));
        add("G", Imf::FLOAT, f.color.data() + 1, 3 * sizeof(float));
        add("B", Imf::FLOAT, f.color.data() + 2, 3 * sizeof(float));
    }
    if (!f.depth.empty()) add("depth.Z", Imf::FLOAT, f.depth.data(), sizeof(float));
    if (!f.primId.empty()) add("primid.id", Imf::UINT, f.primId.data(), sizeof(uint32_t));
    if (!f.normal.empty()) {
        add("normal.X", Imf::FLOAT, f.normal.data() + 0, 3 * sizeof(float));
        add("normal.Y", Imf::FLOAT, f.normal.data() + 1, 3 * sizeof(float));
        add("normal.Z", Imf::FLOAT, f.normal.data() + 2, 3 * sizeof(float));
    }
    Imf::StringVector order;
    for (const auto& [name, values] : f.scalars) {
        // "normal.Y" is the normal's y component; readExr could not tell them apart.
        GRUG_CHECK(!name.empty() && name != "normal", "bad scalar layer name '" << name << "'");
        checkLayerSize(name.c_str(), values.size(), 1, f);
        GRUG_CHECK(!values.empty(), "scalar layer '" << name << "' is empty");
        add(name + ".Y", Imf::FLOAT, values.data(), sizeof(float));
        order.push_back(name);
    }
    // The channel list is sorted by name; this keeps the caller's layer order.
    if (!order.empty()) header.insert(kScalarOrderAttr, Imf::StringVectorAttribute(order));

    const std::string tmp = tempPathFor(path);
    try {
        Imf::OutputFile out(tmp.c_str(), header);
        out.setFrameBuffer(frame);
        out.writePixels(f.height);
    } catch (const std::exception& e) {
        std::remove(tmp.c_str());
        throw InputError("cannot write EXR " + path + ": " + e.what());
    }
    commitFileAtomic(tmp, path);
}

FrameLayers readExr(const std::string& path)
{
    try {
        Imf::InputFile in(path.c_str());
        const Imf::Header& header = in.header();
        const Imath::Box2i window = header.dataWindow();
        const int64_t w = int64_t(window.max.x) - window.min.x + 1;
        const int64_t h = int64_t(window.max.y) - window.min.y + 1;
        if (w <= 0 || h <= 0 || w > std::numeric_limits<int>::max() || h > std::numeric_limits<int>::max())
            throw InputError("cannot read EXR " + path + ": bad data window");

        FrameLayers f;
        f.width = int(w);
        f.height = int(h);
        const size_t n = f.pixelCount();
        bool hasColor = false, hasNormal = false;
        std::vector<std::string> found; // scalar layer names, channel (alphabetical) order
        for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
            const std::string name = it.name();
            // Subsampled channels (chroma) are not ours and would need other buffer sizes.
            if (it.channel().xSampling != 1 || it.channel().ySampling != 1) continue;
            if (name == "R" || name == "G" || name == "B")
                hasColor = true;
            else if (name == "normal.X" || name == "normal.Y" || name == "normal.Z")
                hasNormal = true;
            else if (name == "depth.Z")
                f.depth.assign(n, kInf);
            else if (name == "primid.id")
                f.primId.assign(n, kMissPrimId);
            else if (name.size() > 2 && name.compare(name.size() - 2, 2, ".Y") == 0)
                found.push_back(name.substr(0, name.size() - 2));
        }

        // Scalars in the writer's order first, then any others.
        std::set<std::string> pending(found.begin(), found.end());
        if (const auto* attr = header.findTypedAttribute<Imf::StringVectorAttribute>(kScalarOrderAttr))
            for (const std::string& name : attr->value())
                if (pending.erase(name)) f.scalars.emplace_back(name, std::vector<float>(n, 0.0f));
        for (const std::string& name : found)
            if (pending.erase(name)) f.scalars.emplace_back(name, std::vector<float>(n, 0.0f));

        // All layer vectors have their final size now, so the slice pointers stay valid.
        Imf::FrameBuffer frame;
        auto add = [&](const char* name, Imf::PixelType type, void* base, size_t stride, double fill) {
            frame.insert(name, Imf::Slice::Make(type, base, window, stride, 0, 1, 1, fill));
        };
        if (hasColor) {
            f.color.assign(3 * n, 0.0f);
            add("R", Imf::FLOAT, f.color.data() + 0, 3 * sizeof(float), 0.0);
            add("G", Imf::FLOAT, f.color.data() + 1, 3 * sizeof(float), 0.0);
            add("B", Imf::FLOAT, f.color.data() + 2, 3 * sizeof(float), 0.0);
        }
        if (!f.depth.empty()) add("depth.Z", Imf::FLOAT, f.depth.data(), sizeof(float), double(kInf));
        if (!f.primId.empty()) add("primid.id", Imf::UINT, f.primId.data(), sizeof(uint32_t), double(kMissPrimId));
        if (hasNormal) {
            f.normal.assign(3 * n, 0.0f);
            add("normal.X", Imf::FLOAT, f.normal.data() + 0, 3 * sizeof(float), 0.0);
            add("normal.Y", Imf::FLOAT, f.normal.data() + 1, 3 * sizeof(float), 0.0);
            add("normal.Z", Imf::FLOAT, f.normal.data() + 2, 3 * sizeof(float), 0.0);
        }
        for (auto& [name, values] : f.scalars)
            add((name + ".Y").c_str(), Imf::FLOAT, values.data(), sizeof(float), 0.0);

        in.setFrameBuffer(frame);
        in.readPixels(window.min.y, window.max.y);
        return f;
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError("cannot read EXR " + path + ": " + e.what());
    }
}

// ---------------------------------------------------------------------- PNG previews

float falseColorMax(const std::vector<float>& values, float maxValue)
{
    if (std::isfinite(maxValue) && maxValue > 0.0f) return maxValue;
    std::vector<float> finite;
    finite.reserve(values.size());
    for (float v : values)
        if (std::isfinite(v)) finite.push_back(v);
    float top = 0.0f;
    if (!finite.empty()) {
        // Nearest rank: the smallest value with at least 99% of the values at or below it.
        const size_t rank = (finite.size() * 99 + 99) / 100; // ceil(0.99 n), >= 1
        std::nth_element(finite.begin(), finite.begin() + std::ptrdiff_t(rank - 1), finite.end());
        top = finite[rank - 1];
    }
    // A percentile scale keeps one hot pixel from flattening the rest of the image.
    return top > 0.0f ? top : 1.0f;
}

std::vector<uint8_t> falseColorPixels(const std::vector<float>& values, float maxValue)
{
    const float top = falseColorMax(values, maxValue);
    std::vector<uint8_t> rgb(values.size() * 3, 0);
    for (size_t i = 0; i < values.size(); ++i) {
        const float v = values[i];
        if (std::isnan(v)) continue; // black: not a colour of the map
        const float t = std::clamp(v / top, 0.0f, 1.0f);
        const size_t k = size_t(std::lround(t * 255.0f)) * 3;
        rgb[3 * i + 0] = kViridis[k + 0];
        rgb[3 * i + 1] = kViridis[k + 1];
        rgb[3 * i + 2] = kViridis[k + 2];
    }
    return rgb;
}

std::vector<uint8_t> toneMappedPixels(const FrameLayers& f)
{
    GRUG_CHECK(!f.color.empty() && f.color.size() == 3 * f.pixelCount(),
               "colour layer has " << f.color.size() << " values for a " << sizeText(f.width, f.height) << " frame");
    std::vector<uint8_t> rgb(f.color.size());
    for (size_t i = 0; i < f.color.size(); ++i) rgb[i] = toByte(srgbEncode(f.color[i]));
    return rgb;
}

void writePngFalseColor(const std::string& path, int width, int height, const std::vector<float>& values,
                        float maxValue)
{
    requireImageSize("PNG", path, width, height);
    GRUG_CHECK(values.size() == size_t(width) * size_t(height),
               "false-colour layer has " << values.size() << " values for a " << sizeText(width, height) << " image");
    writePngRgb8(path, falseColorPixels(values, maxValue), width, height);
}

void writePngColor(const std::string& path, const FrameLayers& f)
{
    requireImageSize("PNG", path, f.width, f.height);
    writePngRgb8(path, toneMappedPixels(f), f.width, f.height);
}

} // namespace grug
