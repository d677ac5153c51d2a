// tinygltf's implementation, compiled here with the fuzzers' sanitizer and coverage
// flags instead of linking Debian's uninstrumented libtinygltf.so (same 2.7 header).
// The loader always installs its own image callback, so stb_image is not needed.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
