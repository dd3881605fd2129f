#pragma once
// Labels of a user's own takes from a CSV file, so they need no renaming. The first line
// names the columns (any order, case-insensitive, other columns ignored):
//   file    the take's file name (matched against the name in the data folder)
//   action  what the take does ("walk")
//   class   its style on an emotion scale: normal, happy, sad, angry, active, exhausted
//   or, instead of class,
//   emotion and strength: happiness, anger or energy and the class's level on that scale
//           (happiness: sad -1, normal 0, happy 1; anger: normal 0, angry 1; energy:
//           exhausted -1, normal 0, active 1)
// Fields may be quoted ("a, b"); blank lines are skipped.
//
// Thread safety: read_take_labels reads only its file; calls may run at once.
#include <map>
#include <string>

#include "emotune/motion/motion_dataset.h"

namespace emotune::motion {

// File name -> its label. Throws FileError for a file that is not a readable regular
// file, and std::runtime_error "path:line: problem" for an empty file, missing columns,
// an unknown class, emotion or strength, an empty field, or a file named twice.
std::map<std::string, TakeName> read_take_labels(const std::string& csv_path);

}  // namespace emotune::motion
