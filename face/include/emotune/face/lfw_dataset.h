#pragma once
// Labeled Faces in the Wild on disk: the image list and the two label sources
// (Kumar et al. attribute scores, crowd-sourced expression labels).
#include <string>
#include <unordered_map>
#include <vector>

#include "emotune/core/errors.h"

namespace emotune {

// Image paths relative to <lfw_dir>/images ("Name/Name_0001.jpg"), sorted. Throws
// std::runtime_error naming the folder when it holds no images.
std::vector<std::string> list_lfw_images(const std::string& lfw_dir);

// The person of an LFW relative path ("Name/Name_0001.jpg" -> "Name").
std::string lfw_person(const std::string& relative_path);

// One real-valued column of kumar_attributes_subset.tsv (columns person, imagenum, then
// attributes) keyed by relative path. Throws std::runtime_error naming the file and
// the problem (missing column, short row, non-numeric value).
std::unordered_map<std::string, double> read_kumar_attribute(const std::string& tsv_path,
                                                             const std::string& column);

// expressions.csv (columns image, emotion; image is the file name without the person
// folder) keyed by relative path. Throws std::runtime_error naming the file on a bad row.
std::unordered_map<std::string, std::string> read_expressions(const std::string& csv_path);

}  // namespace emotune
