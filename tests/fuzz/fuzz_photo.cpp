// Photo bytes -> decode_photo (JPEG, PNG, TIFF, BMP, WebP with EXIF, XMP and ICC). PhotoError
// is the documented refusal; anything else fails the run. Photos are capped at 4 megapixels
// here (the default 200 would let one header claim ~0.6 GB, over the fuzzer's memory limit).
#include <vector>

#include "emotune/face/photo_io.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  emotune::PhotoReadSettings settings;
  settings.max_pixels = 4'000'000;
  try {
    (void)emotune::decode_photo(std::vector<unsigned char>(data, data + size), "fuzz", settings);
  } catch (const emotune::PhotoError&) {
  }
  return 0;
}
