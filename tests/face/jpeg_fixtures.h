#pragma once
// JPEG fixtures made in the tests from the committed sample PNG with libjpeg directly, so
// each coding choice (chroma sampling, progressive, restart markers, EXIF orientation) is
// exactly what the test asks for; and a reader of a JPEG's coding parameters.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <jpeglib.h>
#include <opencv2/core.hpp>

namespace emotune::test {

struct JpegCoding {
  int quality = 80;
  int h = 1, v = 1;          // luma sampling factors (chroma 1x1): 1x1 = 4:4:4, 2x1 = 4:2:2, 2x2 = 4:2:0
  bool progressive = false;
  int restart_interval = 0;  // in MCUs (0: none)
  int orientation = 1;       // > 1: an EXIF APP1 with this orientation tag
};

// `stored` (8-bit grey or BGR, as the file stores it) as a JPEG coded as `coding`, with
// optimized Huffman tables.
inline std::vector<unsigned char> make_jpeg(const cv::Mat& stored, const JpegCoding& coding) {
  jpeg_compress_struct cinfo;
  jpeg_error_mgr errors;
  cinfo.err = jpeg_std_error(&errors);
  jpeg_create_compress(&cinfo);
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  jpeg_mem_dest(&cinfo, &buffer, &size);
  cinfo.image_width = static_cast<JDIMENSION>(stored.cols);
  cinfo.image_height = static_cast<JDIMENSION>(stored.rows);
  cinfo.input_components = stored.channels();
  cinfo.in_color_space = stored.channels() == 1 ? JCS_GRAYSCALE : JCS_EXT_BGR;
  jpeg_set_defaults(&cinfo);
  jpeg_set_quality(&cinfo, coding.quality, TRUE);
  if (stored.channels() == 3) {
    cinfo.comp_info[0].h_samp_factor = coding.h;
    cinfo.comp_info[0].v_samp_factor = coding.v;
  }
  cinfo.optimize_coding = TRUE;
  cinfo.restart_interval = static_cast<unsigned>(coding.restart_interval);
  if (coding.progressive) jpeg_simple_progression(&cinfo);
  jpeg_start_compress(&cinfo, TRUE);
  if (coding.orientation > 1) {
    // A minimal little-endian EXIF block: IFD0 with one SHORT tag, Orientation (0x0112).
    const unsigned char exif[] = {'E', 'x', 'i', 'f', 0, 0, 'I', 'I', 42, 0, 8, 0, 0, 0, 1, 0, 0x12, 0x01, 3, 0, 1, 0, 0, 0,
                                  static_cast<unsigned char>(coding.orientation), 0, 0, 0, 0, 0, 0, 0};
    jpeg_write_marker(&cinfo, JPEG_APP0 + 1, exif, sizeof exif);
  }
  while (cinfo.next_scanline < cinfo.image_height) {
    JSAMPROW row = const_cast<JSAMPROW>(stored.ptr(static_cast<int>(cinfo.next_scanline)));
    jpeg_write_scanlines(&cinfo, &row, 1);
  }
  jpeg_finish_compress(&cinfo);
  std::vector<unsigned char> bytes(buffer, buffer + size);
  jpeg_destroy_compress(&cinfo);
  std::free(buffer);
  return bytes;
}

inline void write_bytes(const std::filesystem::path& file, const std::vector<unsigned char>& bytes) {
  std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                              static_cast<std::streamsize>(bytes.size()));
}

inline std::vector<unsigned char> read_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// What a JPEG file says about its coding.
struct JpegHeader {
  int width = 0, height = 0, components = 0;
  std::vector<std::pair<int, int>> sampling;  // per component (h, v)
  std::vector<std::vector<unsigned>> quant_tables;  // per component, its table's 64 values
  bool progressive = false;
  unsigned restart_interval = 0;
};

inline JpegHeader read_jpeg_header(const std::vector<unsigned char>& bytes) {
  jpeg_decompress_struct cinfo;
  jpeg_error_mgr errors;
  cinfo.err = jpeg_std_error(&errors);
  jpeg_create_decompress(&cinfo);
  jpeg_mem_src(&cinfo, bytes.data(), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(&cinfo, TRUE);
  JpegHeader header;
  header.width = static_cast<int>(cinfo.image_width);
  header.height = static_cast<int>(cinfo.image_height);
  header.components = cinfo.num_components;
  header.progressive = cinfo.progressive_mode;
  header.restart_interval = cinfo.restart_interval;
  for (int c = 0; c < cinfo.num_components; ++c) {
    header.sampling.emplace_back(cinfo.comp_info[c].h_samp_factor, cinfo.comp_info[c].v_samp_factor);
    const JQUANT_TBL* table = cinfo.quant_tbl_ptrs[cinfo.comp_info[c].quant_tbl_no];
    header.quant_tables.emplace_back(table->quantval, table->quantval + DCTSIZE2);
  }
  jpeg_destroy_decompress(&cinfo);
  return header;
}

}  // namespace emotune::test
