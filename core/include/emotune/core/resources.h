#pragma once
// Where Emotune finds what it ships (the face model, the motion models, the sample photo)
// and dlib's landmark model: one lookup shared by the CLI, Studio, tests and benchmarks.
//
// For each resource the first of these wins:
//   1. the command's own option (--model, --models, --landmarks), handled by the caller;
//   2. the resource's own variable: EMOTUNE_FACE_MODEL, EMOTUNE_MOTION_MODELS or
//      EMOTUNE_LANDMARKS (a file or folder, used as given);
//   3. the entry under the resources folder (below), when it exists;
//   4. for the landmark model only, dlib's file from Debian's libdlib-data
//      (kDefaultLandmarkModel in emotune/face/landmark_detector.h).
// The resources folder is $EMOTUNE_RESOURCES when it names a folder, else the first
// share/emotune found in the running program's folder or one of its three parents: an
// installed prefix (<prefix>/bin/emotune finds <prefix>/share/emotune) or a build tree,
// whose configure step links <build>/share/emotune to the source tree's resources/. No
// path of the source tree is compiled into any library.
//
// Thread safety: each call reads the environment and the file system afresh; safe to call
// from any thread while nobody changes the environment.
#include <filesystem>
#include <string>

namespace emotune {

// The resources folder as above, absolute; empty when none exists.
std::filesystem::path resources_dir();

// The resource `relative` (e.g. "face/happiness.yml"): the value of the variable named
// `override_variable` when it is set and not empty (not checked: the reader reports a bad
// path), else resources_dir() / relative when that exists; empty otherwise.
// `override_variable` may be nullptr (no variable).
std::filesystem::path shipped_resource(const std::string& relative, const char* override_variable);

}  // namespace emotune
