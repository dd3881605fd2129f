#pragma once
// The photo warp: free functions on plain matrices.
//
// From sparse matches (points that move, points held fixed) a backward dense flow is
// interpolated on a coarse grid over a region, upsampled, and applied with cv::remap
// (fixed-point maps) inside that region only: output(p) = input(p + flow(p)). A ring of
// anchors on the region border is held fixed and the flow is exactly zero on the border,
// so pixels outside the region are never touched and the edit has no seam. The flow is
// damped (scaled towards zero) where needed so that it never folds nor smears: the
// Jacobian determinant of p -> p + flow(p) stays >= FlowWarpSettings::min_jacobian and
// its magnification <= FlowWarpSettings::max_stretch everywhere (at the coarse nodes).
//
// Thread safety: pure functions; safe to call from many threads at once.
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "emotune/core/errors.h"

namespace emotune {

// One face to warp, in image pixel coordinates.
struct FaceWarp {
  cv::Rect region;                   // what may change; clipped to the image by the warp
  std::vector<cv::Point2f> source;   // each point where it is in the input ...
  std::vector<cv::Point2f> target;   // ... and where it must be in the output (same size)
};

enum class FlowInterpolator {
  kThinPlateSpline,  // the spline of cv::ThinPlateSplineShapeTransformer (the default: see docs/editing.md)
  kEdgeAware,        // cv::ximgproc::EdgeAwareInterpolator, guided by the image
};

struct FlowWarpSettings {
  FlowInterpolator interpolator = FlowInterpolator::kThinPlateSpline;
  int grid_size = 40;         // nodes along the region's longer side (coarse flow grid)
  int anchors_per_side = 8;   // fixed points along each side of the region border
  double min_jacobian = 0.1;  // the flow is damped until det J >= this everywhere (0..1)
  // ... and until no pixel is magnified more than this in any direction (1 / the smaller
  // singular value of J; 0: no bound): a warp that pulls a few pixels over many smears
  // them, whatever the resampling.
  double max_stretch = 3.0;
  // Smoothing of the thin-plate spline (OpenCV's regularization parameter, for a region
  // scaled to 150 units; 0 interpolates exactly): averages the conflicting motions of
  // points a few pixels apart (the inner lips) instead of folding there, so that the
  // whole field needs damping far less often (docs/editing.md).
  double spline_regularization = 30.0;
  // How the warp resamples the pixels (cv::InterpolationFlags): bicubic, because bilinear
  // averages neighbours wherever the flow is not whole-pixel and so softens the lips
  // (docs/editing.md "Sharpness, stretch and teeth").
  int interpolation = cv::INTER_CUBIC;
};

// The region a face's warp may change: the bounding box of `points` grown by `margin`
// times its size on every side, clipped to `image_size`. Empty if nothing is inside.
cv::Rect face_warp_region(const std::vector<cv::Point2f>& points, cv::Size image_size,
                          double margin = 0.25);

// The coarse backward flow of `warp` (region relative, CV_32FC2, pixels): node (i, j)
// sits at region pixel ((i + 0.5) * w / cols - 0.5, (j + 0.5) * h / rows - 0.5), the
// positions cv::resize(INTER_LINEAR) interpolates between, so that resizing it to the
// region size gives the dense flow. The outermost ring of nodes is exactly zero; the
// field is damped to keep min_jacobian and max_stretch. `image` guides kEdgeAware
// (ignored otherwise).
// Requires source.size() == target.size(), and `image` for kEdgeAware (else
// InvalidArgument); an empty region gives an empty matrix. kEdgeAware throws
// std::runtime_error when OpenCV's ximgproc library cannot be loaded (it is loaded on use).
cv::Mat coarse_backward_flow(const FaceWarp& warp, cv::Size image_size,
                             const FlowWarpSettings& settings, const cv::Mat& image = {});

// The dense backward flow over `region_size` from a coarse one (cv::resize, bilinear).
cv::Mat dense_flow(const cv::Mat& coarse, cv::Size region_size);

// The smallest Jacobian determinant of p -> p + flow(p) over a dense CV_32FC2 flow, by
// forward differences (1 for an empty or zero flow).
double min_flow_jacobian(const cv::Mat& flow);

// The largest magnification of p -> p + flow(p) over a dense CV_32FC2 flow: 1 / the
// smaller singular value of its Jacobian, by forward differences (1 for an empty or zero
// flow; a fold's magnification is large, not negative).
double max_flow_stretch(const cv::Mat& flow);

// destination(p) = source(p + flow(p)) for every pixel p, with cv::remap through
// fixed-point maps (CV_16SC2), `interpolation` (cv::INTER_LINEAR or INTER_CUBIC) and
// border replication. `source` and `destination` are images (or region views) of the
// flow's size and the same type, not sharing pixels. Any depth and channel count
// cv::remap takes (8U, 16U, 32F; 1-4 channels).
void apply_backward_flow(const cv::Mat& source, const cv::Mat& flow, cv::Mat& destination,
                         int interpolation = cv::INTER_LINEAR);

// Warps every face of `faces` in turn and returns the result; the input is not changed.
// Faces whose points do not move return the input's pixels exactly.
cv::Mat warp_faces(const cv::Mat& image, const std::vector<FaceWarp>& faces,
                   const FlowWarpSettings& settings = {});

// As warp_faces, into `output` (the size and type of `image`, not sharing its pixels):
// writes every face region (warped, or copied from `image` when it does not move) and
// nothing else, so a buffer reused between calls costs no full-image copy.
void warp_faces_into(const cv::Mat& image, const std::vector<FaceWarp>& faces,
                     const FlowWarpSettings& settings, cv::Mat& output);

}  // namespace emotune
