#pragma once
// libjpeg's error manager for photo_io's JPEG code (private to emotune_face): nothing is
// printed. A fatal error, and any warning libjpeg gives for damaged data ("Corrupt JPEG
// data: ...", "Premature end of JPEG file"), jumps back to the setjmp of the caller with
// the message kept; other warnings are collected.
//
// Use: JpegMessages m(&warnings); cinfo.err = m.install(); if (setjmp(m.jump)) {...}
// Every C++ object the jumping code path touches must exist before the setjmp.
#include <csetjmp>
#include <cstdio>  // jpeglib.h needs FILE
#include <string>
#include <vector>

#include <jpeglib.h>

namespace emotune::codec {

struct JpegMessages {
  struct Link {  // standard layout: libjpeg's pointer to `manager` is a pointer to this
    jpeg_error_mgr manager;
    JpegMessages* owner;
  } link;
  std::jmp_buf jump;
  std::string problem;  // after the jump: "corrupt JPEG data (...)" and the like
  std::vector<std::string>* warnings;

  explicit JpegMessages(std::vector<std::string>* warnings_out = nullptr) : warnings(warnings_out) {}
  jpeg_error_mgr* install();
};

}  // namespace emotune::codec
