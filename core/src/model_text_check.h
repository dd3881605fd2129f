#pragma once
// What cv::FileStorage gets wrong about a model file's text, checked before it parses it.
// OpenCV 4.6 reads an integer beyond 32 bits as a wrapped one (3000000000 as -1294967296)
// and parses nesting by recursion, one level per bracket, tag or indented line, which
// overflows the stack some ten thousand levels deep.
#include <string>

namespace emotune::detail {

// The deepest nesting a model file may have: a bracket, an XML element or a column of a
// line's indentation (spaces and YAML "- " markers) each count one. Emotune's own files
// nest below 30.
inline constexpr int kMaxModelNesting = 512;

// Throws ModelFormatError naming `name`, the line and its text for an integer token
// (decimal, or 0x hex as OpenCV reads it) outside the 32-bit range, and for nesting
// deeper than kMaxModelNesting. Quoted strings and # comments are not looked into.
void check_model_text(const std::string& text, const std::string& name);

}  // namespace emotune::detail
