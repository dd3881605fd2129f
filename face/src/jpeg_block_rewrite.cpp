// A JPEG edit that re-encodes only the MCUs whose pixels changed (photo_codecs.h).
//
// The changed MCUs' new coefficients come from libjpeg itself: the MCU-aligned box around
// them is compressed with the source's critical parameters (sampling, quantization tables)
// and read back as coefficients, so colour conversion, downsampling, forward DCT and
// quantization are exactly libjpeg's. Their blocks replace the source's; every other
// block is the source's, bit for bit.
#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "jpeg_messages.h"
#include "photo_codecs.h"

namespace emotune::codec {

namespace {

// The source's Huffman tables may lack codes the new blocks need: optimized tables fit all.
void copy_coding(const jpeg_decompress_struct& from, jpeg_compress_struct& to) {
  to.restart_interval = from.restart_interval;
  to.arith_code = from.arith_code;
  to.optimize_coding = TRUE;
  if (from.progressive_mode) jpeg_simple_progression(&to);
}

// Which MCUs (units of unit_w x unit_h pixels, row-major) hold a changed pixel; row by
// row, without a difference image (a 12 MP photo would need 36 MB for it).
std::vector<bool> changed_units(const cv::Mat& original, const cv::Mat& edited, int unit_w, int unit_h,
                                int columns, int rows) {
  const std::size_t pixel = original.elemSize();
  std::vector<bool> changed(static_cast<std::size_t>(columns) * rows, false);
  for (int y = 0; y < original.rows; ++y) {
    const unsigned char* a = original.ptr(y);
    const unsigned char* b = edited.ptr(y);
    for (int ux = 0; ux < columns; ++ux) {
      const std::size_t index = static_cast<std::size_t>(y / unit_h) * columns + ux;
      if (changed[index]) continue;
      const std::size_t from = static_cast<std::size_t>(ux) * unit_w * pixel;
      const std::size_t length = static_cast<std::size_t>(std::min(unit_w, original.cols - ux * unit_w)) * pixel;
      changed[index] = std::memcmp(a + from, b + from, length) != 0;
    }
  }
  return changed;
}

}  // namespace

std::optional<Bytes> rewrite_changed_jpeg_blocks(const Bytes& source, const cv::Mat& original, const cv::Mat& edited,
                                                 std::size_t* changed_mcus) {
  CV_Assert(original.size() == edited.size() && original.type() == edited.type() && edited.depth() == CV_8U);
  jpeg_decompress_struct src, box_in;
  jpeg_compress_struct box_out, dst;
  JpegMessages messages;
  unsigned char *box_bytes = nullptr, *out_bytes = nullptr;
  unsigned long box_size = 0, out_size = 0;
  std::optional<Bytes> result;
  std::vector<bool> changed;
  src.err = box_in.err = box_out.err = dst.err = messages.install();
  jpeg_create_decompress(&src);
  jpeg_create_decompress(&box_in);
  jpeg_create_compress(&box_out);
  jpeg_create_compress(&dst);
  const auto release = [&] {
    jpeg_destroy_compress(&dst);
    jpeg_destroy_compress(&box_out);
    jpeg_destroy_decompress(&box_in);
    jpeg_destroy_decompress(&src);
    std::free(box_bytes);
    std::free(out_bytes);
  };
  if (setjmp(messages.jump)) {
    release();
    throw CodecError("cannot rewrite the JPEG: " + messages.problem);
  }
  jpeg_mem_src(&src, source.data(), static_cast<unsigned long>(source.size()));
  jpeg_read_header(&src, TRUE);
  const bool grey = src.jpeg_color_space == JCS_GRAYSCALE && src.num_components == 1;
  const bool colour = (src.jpeg_color_space == JCS_YCbCr || src.jpeg_color_space == JCS_RGB) && src.num_components == 3;
  const bool fits = (grey && edited.channels() == 1) || (colour && edited.channels() == 3);
  if (fits && static_cast<int>(src.image_width) == edited.cols && static_cast<int>(src.image_height) == edited.rows) {
    jvirt_barray_ptr* coefficients = jpeg_read_coefficients(&src);
    const int unit_w = 8 * src.max_h_samp_factor, unit_h = 8 * src.max_v_samp_factor;
    const int columns = (edited.cols + unit_w - 1) / unit_w, rows = (edited.rows + unit_h - 1) / unit_h;
    changed = changed_units(original, edited, unit_w, unit_h, columns, rows);
    int x0 = columns, y0 = rows, x1 = -1, y1 = -1;  // the changed units' bounding box
    for (int uy = 0; uy < rows; ++uy)
      for (int ux = 0; ux < columns; ++ux)
        if (changed[static_cast<std::size_t>(uy) * columns + ux]) {
          x0 = std::min(x0, ux), y0 = std::min(y0, uy), x1 = std::max(x1, ux), y1 = std::max(y1, uy);
        }
    if (changed_mcus) *changed_mcus = static_cast<std::size_t>(std::count(changed.begin(), changed.end(), true));
    if (x1 >= 0) {
      // The box, MCU-aligned (its right and bottom edges are MCU edges or the photo's, so
      // libjpeg pads it as it padded the source), compressed with the source's tables.
      const cv::Rect box(x0 * unit_w, y0 * unit_h, std::min(edited.cols, (x1 + 1) * unit_w) - x0 * unit_w,
                         std::min(edited.rows, (y1 + 1) * unit_h) - y0 * unit_h);
      jpeg_mem_dest(&box_out, &box_bytes, &box_size);
      jpeg_copy_critical_parameters(&src, &box_out);
      box_out.image_width = static_cast<JDIMENSION>(box.width);
      box_out.image_height = static_cast<JDIMENSION>(box.height);
      box_out.in_color_space = grey ? JCS_GRAYSCALE : JCS_EXT_BGR;
      box_out.input_components = edited.channels();
      jpeg_start_compress(&box_out, TRUE);
      while (box_out.next_scanline < box_out.image_height) {
        JSAMPROW row = const_cast<JSAMPROW>(edited.ptr(box.y + static_cast<int>(box_out.next_scanline)) +
                                            static_cast<std::size_t>(box.x) * edited.channels());
        jpeg_write_scanlines(&box_out, &row, 1);
      }
      jpeg_finish_compress(&box_out);
      jpeg_mem_src(&box_in, box_bytes, box_size);
      jpeg_read_header(&box_in, TRUE);
      jvirt_barray_ptr* box_coefficients = jpeg_read_coefficients(&box_in);
      for (int c = 0; c < src.num_components; ++c) {
        const jpeg_component_info& comp = src.comp_info[c];
        const int h = comp.h_samp_factor, v = comp.v_samp_factor;
        for (int uy = y0; uy <= y1; ++uy)
          for (int by = uy * v; by < (uy + 1) * v; ++by) {
            JBLOCKARRAY target = (*src.mem->access_virt_barray)(reinterpret_cast<j_common_ptr>(&src), coefficients[c],
                                                                static_cast<JDIMENSION>(by), 1, TRUE);
            JBLOCKARRAY from = (*box_in.mem->access_virt_barray)(reinterpret_cast<j_common_ptr>(&box_in),
                                                                 box_coefficients[c],
                                                                 static_cast<JDIMENSION>(by - y0 * v), 1, FALSE);
            for (int ux = x0; ux <= x1; ++ux)
              if (changed[static_cast<std::size_t>(uy) * columns + ux])
                std::memcpy(target[0] + ux * h, from[0] + (ux - x0) * h, sizeof(JBLOCK) * static_cast<std::size_t>(h));
          }
      }
    }
    jpeg_mem_dest(&dst, &out_bytes, &out_size);
    jpeg_copy_critical_parameters(&src, &dst);
    copy_coding(src, dst);
    jpeg_write_coefficients(&dst, coefficients);
    jpeg_finish_compress(&dst);
    result = Bytes(out_bytes, out_bytes + out_size);
  }
  release();
  return result;
}

}  // namespace emotune::codec
