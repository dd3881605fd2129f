#pragma once
// Labeled Faces in the Wild on disk: the image list and the two label sources
// (Kumar et al. attribute scores, crowd-sourced expression labels). Free functions that
// read only their files; they may run on many threads at once.
#include <string>
#include <unordered_map>
#include <vector>

#include "emotune/core/errors.h"

namespace emotune {

// Image paths relative to <lfw_dir>/images ("Name/Name_0001.jpg"; regular *.jpg files),
// sorted. Throws std::runtime_error naming the folder when it holds no images.
std::vector<std::string> list_lfw_images(const std::string& lfw_dir);

// The person of an LFW relative path ("Name/Name_0001.jpg" -> "Name").
std::string lfw_person(const std::string& relative_path);

// One real-valued column of kumar_attributes_subset.tsv (columns person, imagenum, then
// attributes) keyed by relative path. Throws naming the file and the problem: FileError
// for a file that is not a readable regular file, std::runtime_error for an empty file, a
// wrong header, a missing column or a short row, FormatError ("line N") for a value that
// is not a number.
std::unordered_map<std::string, double> read_kumar_attribute(const std::string& tsv_path,
                                                             const std::string& column);

// expressions.csv (columns image, emotion; image is the file name without the person
// folder) keyed by relative path. Throws FileError as read_kumar_attribute, and
// std::runtime_error naming the file on a wrong header or a bad row.
std::unordered_map<std::string, std::string> read_expressions(const std::string& csv_path);

}  // namespace emotune
