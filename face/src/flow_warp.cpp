#include "emotune/face/flow_warp.h"

#include <dlfcn.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/sparse_match_interpolator.hpp>

namespace emotune {
namespace {

struct CoarseGrid {
  int cols = 0, rows = 0;
  double step_x = 1.0, step_y = 1.0;  // region pixels per node
  // region pixel coordinate of node i (the centre convention of cv::resize)
  cv::Point2f node(int i, int j) const {
    return {static_cast<float>((i + 0.5) * step_x - 0.5), static_cast<float>((j + 0.5) * step_y - 0.5)};
  }
  cv::Point2f to_grid(const cv::Point2f& p) const {
    return {static_cast<float>((p.x + 0.5) / step_x - 0.5), static_cast<float>((p.y + 0.5) / step_y - 0.5)};
  }
};

CoarseGrid make_grid(cv::Size region, int grid_size) {
  const int longer = std::max(region.width, region.height);
  const double step = std::max(1.0, static_cast<double>(longer) / std::max(grid_size, 4));
  CoarseGrid grid;
  grid.cols = std::clamp(static_cast<int>(std::lround(region.width / step)), std::min(4, region.width), region.width);
  grid.rows = std::clamp(static_cast<int>(std::lround(region.height / step)), std::min(4, region.height), region.height);
  grid.step_x = static_cast<double>(region.width) / grid.cols;
  grid.step_y = static_cast<double>(region.height) / grid.rows;
  return grid;
}

// Control points in region coordinates: where each point lands (target) and the backward
// displacement there (source - target). Anchors on the border carry zero displacement.
struct Controls {
  std::vector<cv::Point2f> at, displacement;
};

Controls make_controls(const FaceWarp& warp, const cv::Rect& region, int anchors_per_side) {
  Controls c;
  const cv::Point2f origin(static_cast<float>(region.x), static_cast<float>(region.y));
  for (std::size_t i = 0; i < warp.target.size(); ++i) {
    const cv::Point2f t = warp.target[i] - origin;
    if (t.x < 0 || t.y < 0 || t.x > region.width - 1 || t.y > region.height - 1) continue;
    // Two controls at one spot would make the spline singular: keep the first.
    const bool duplicate = std::any_of(c.at.begin(), c.at.end(), [&](const cv::Point2f& q) {
      return std::abs(q.x - t.x) + std::abs(q.y - t.y) < 0.5f;
    });
    if (duplicate) continue;
    c.at.push_back(t);
    c.displacement.push_back(warp.source[i] - warp.target[i]);
  }
  const float w = static_cast<float>(region.width - 1), h = static_cast<float>(region.height - 1);
  const int n = std::max(anchors_per_side, 2);
  for (int k = 0; k < n; ++k) {
    const float a = static_cast<float>(k) / (n - 1);
    for (const cv::Point2f p : {cv::Point2f(a * w, 0), cv::Point2f(a * w, h),
                                cv::Point2f(0, a * h), cv::Point2f(w, a * h)}) {
      const bool near_control = std::any_of(c.at.begin(), c.at.end(), [&](const cv::Point2f& q) {
        return std::abs(q.x - p.x) + std::abs(q.y - p.y) < 2.0f;
      });
      if (near_control) continue;
      c.at.push_back(p);
      c.displacement.push_back({0, 0});
    }
  }
  return c;
}

// The spline is fitted in coordinates where the region's longer side is 150 units (an LFW
// face region), so that its regularization means the same for a 250-pixel and a 12 MP face.
// Hand-written, with the mathematics of OpenCV 4.6's ThinPlateSplineShapeTransformer:
// its scalar per-point evaluation (a logf per node and control) was the batch's largest
// cost; here each control's kernel is evaluated over all nodes at once (vectorised log).
cv::Mat thin_plate_flow(const Controls& c, const CoarseGrid& grid, double regularization) {
  const float unit = static_cast<float>(150.0 / std::max(grid.cols * grid.step_x, grid.rows * grid.step_y));
  // OpenCV's kernel: U = r2 log(r2 + FLT_EPSILON), r2 the squared distance.
  const auto kernel = [](const Eigen::ArrayXf& r2) -> Eigen::ArrayXf { return r2 * (r2 + FLT_EPSILON).log(); };
  const int n = static_cast<int>(c.at.size());
  Eigen::ArrayXf cx(n), cy(n);
  for (int i = 0; i < n; ++i) {
    cx[i] = c.at[i].x * unit;
    cy[i] = c.at[i].y * unit;
  }
  // L (w | a) = (v | 0) with L = [K P; P' 0], K's diagonal the regularization, P = [1 x y].
  // v is the displacement rather than the target position: the system is linear and P holds
  // the identity, so the spline of the targets minus the position is this one, without the
  // cancellation of subtracting two positions 150 units large. Evaluated at the nodes it
  // gives where each node samples from (the backward flow, in pixels).
  Eigen::MatrixXd system = Eigen::MatrixXd::Zero(n + 3, n + 3);
  Eigen::MatrixX2d values = Eigen::MatrixX2d::Zero(n + 3, 2);
  for (int j = 0; j < n; ++j) {
    system.col(j).head(n) = kernel((cx - cx[j]).square() + (cy - cy[j]).square()).cast<double>();
    system(j, j) = regularization;
    system(n, j) = system(j, n) = 1.0;
    system(n + 1, j) = system(j, n + 1) = cx[j];
    system(n + 2, j) = system(j, n + 2) = cy[j];
    values(j, 0) = c.displacement[j].x;
    values(j, 1) = c.displacement[j].y;
  }
  const Eigen::MatrixX2f parameters = system.partialPivLu().solve(values).cast<float>();

  const int nodes = grid.cols * grid.rows;
  Eigen::ArrayXf x(nodes), y(nodes);
  for (int j = 0; j < grid.rows; ++j)
    for (int i = 0; i < grid.cols; ++i) {
      const cv::Point2f p = grid.node(i, j) * unit;
      x[j * grid.cols + i] = p.x;
      y[j * grid.cols + i] = p.y;
    }
  Eigen::ArrayXf fx = parameters(n, 0) + parameters(n + 1, 0) * x + parameters(n + 2, 0) * y;
  Eigen::ArrayXf fy = parameters(n, 1) + parameters(n + 1, 1) * x + parameters(n + 2, 1) * y;
  for (int k = 0; k < n; ++k) {
    const Eigen::ArrayXf u = kernel((x - cx[k]).square() + (y - cy[k]).square());
    fx += parameters(k, 0) * u;
    fy += parameters(k, 1) * u;
  }
  cv::Mat flow(grid.rows, grid.cols, CV_32FC2);
  using Interleaved = Eigen::Map<Eigen::ArrayXf, 0, Eigen::InnerStride<2>>;
  Interleaved(flow.ptr<float>(), nodes) = fx;
  Interleaved(flow.ptr<float>() + 1, nodes) = fy;
  return flow;
}

// opencv_ximgproc links opencv_imgcodecs, and through it GDAL, HDF5 and about 120 more
// shared libraries, which take longer to load than a whole photo edit. So the edge-aware
// variant (a comparison option) opens it on first use instead of every process at start-up;
// the interpolator is then used through its virtual interface alone.
cv::Ptr<cv::ximgproc::EdgeAwareInterpolator> create_edge_aware_interpolator() {
  using Create = cv::Ptr<cv::ximgproc::EdgeAwareInterpolator> (*)();
  static const Create create = [] {
    void* library = ::dlopen(EMOTUNE_XIMGPROC_LIBRARY, RTLD_NOW | RTLD_LOCAL);
    void* symbol = library ? ::dlsym(library, "_ZN2cv8ximgproc27createEdgeAwareInterpolatorEv") : nullptr;
    if (!symbol) {
      const char* why = ::dlerror();
      throw std::runtime_error(std::string("the edge-aware interpolator needs ") + EMOTUNE_XIMGPROC_LIBRARY +
                               " (Debian package libopencv-contrib406): " + (why ? why : "not found"));
    }
    return reinterpret_cast<Create>(symbol);
  }();
  return create();
}

cv::Mat edge_aware_flow(const Controls& c, const CoarseGrid& grid, const cv::Mat& region_pixels) {
  cv::Mat guide;
  cv::resize(region_pixels, guide, cv::Size(grid.cols, grid.rows), 0, 0, cv::INTER_AREA);
  if (guide.depth() != CV_8U) guide.convertTo(guide, CV_8U, guide.depth() == CV_16U ? 1.0 / 257.0 : 255.0);
  if (guide.channels() == 1) cv::cvtColor(guide, guide, cv::COLOR_GRAY2BGR);
  if (guide.channels() == 4) cv::cvtColor(guide, guide, cv::COLOR_BGRA2BGR);
  std::vector<cv::Point2f> from, to;
  const cv::Point2f limit(static_cast<float>(grid.cols - 1), static_cast<float>(grid.rows - 1));
  for (std::size_t i = 0; i < c.at.size(); ++i) {
    cv::Point2f g = grid.to_grid(c.at[i]);
    g.x = std::clamp(g.x, 0.f, limit.x);
    g.y = std::clamp(g.y, 0.f, limit.y);
    from.push_back(g);
    to.push_back(g + cv::Point2f(static_cast<float>(c.displacement[i].x / grid.step_x),
                                 static_cast<float>(c.displacement[i].y / grid.step_y)));
  }
  auto interpolator = create_edge_aware_interpolator();
  interpolator->setK(std::min<int>(128, static_cast<int>(from.size())));
  cv::Mat flow;
  interpolator->interpolate(guide, from, guide, to, flow);
  std::vector<cv::Mat> xy;
  cv::split(flow, xy);
  xy[0] *= grid.step_x;
  xy[1] *= grid.step_y;
  cv::merge(xy, flow);
  return flow;
}

// The smaller singular value of the 2x2 Jacobian [a b; c d]: 1 / how much the warp
// magnifies the photo there, in its most stretched direction.
double smaller_singular_value(double a, double b, double c, double d) {
  const double sum = a * a + b * b + c * c + d * d, det = a * d - b * c;
  return std::sqrt(std::max(0.0, 0.5 * (sum - std::sqrt(std::max(0.0, sum * sum - 4 * det * det)))));
}

// How far each bilinear cell of the map through the grid's nodes (p -> p + scale * flow)
// keeps inside the settings' limits, as the smaller of det J - min_jacobian and (smaller
// singular value of J) - 1 / max_stretch, at the cell's corners: >= 0 keeps both. The
// determinant of a bilinear patch is affine in each coordinate, so its corners bound it;
// the singular value is taken at the same corners. Returns the lowest over all cells;
// `cells`, when given, receives each cell's (rows - 1 x cols - 1, CV_32F).
double grid_margin(const cv::Mat& flow, const CoarseGrid& grid, const FlowWarpSettings& settings, double scale,
                    cv::Mat* cells = nullptr) {
  double lowest = DBL_MAX;
  const float s = static_cast<float>(scale);
  auto position = [&](int i, int j) {
    const cv::Vec2f f = flow.at<cv::Vec2f>(j, i);
    const cv::Point2f n = grid.node(i, j);
    return cv::Point2f(n.x + s * f[0], n.y + s * f[1]);
  };
  if (cells) cells->create(flow.rows - 1, flow.cols - 1, CV_32F);
  for (int j = 0; j + 1 < flow.rows; ++j)
    for (int i = 0; i + 1 < flow.cols; ++i) {
      const cv::Point2f p00 = position(i, j), p10 = position(i + 1, j);
      const cv::Point2f p01 = position(i, j + 1), p11 = position(i + 1, j + 1);
      const cv::Point2f du0 = p10 - p00, du1 = p11 - p01, dv0 = p01 - p00, dv1 = p11 - p10;
      double cell = DBL_MAX;
      for (const auto& [du, dv] : {std::pair{du0, dv0}, std::pair{du0, dv1},
                                   std::pair{du1, dv0}, std::pair{du1, dv1}}) {
        const double a = du.x / grid.step_x, c = du.y / grid.step_x, b = dv.x / grid.step_y, d = dv.y / grid.step_y;
        cell = std::min(cell, a * d - b * c - settings.min_jacobian);
        if (settings.max_stretch > 0) cell = std::min(cell, smaller_singular_value(a, b, c, d) - 1 / settings.max_stretch);
      }
      if (cells) cells->at<float>(j, i) = static_cast<float>(cell);
      lowest = std::min(lowest, cell);
    }
  return lowest;
}

// Damps the flow only around the cells that fold or stretch too far (grid_margin < 0):
// the nodes of each such cell and their neighbours are scaled down a little, the scale map
// smoothed (so the damping leaves no step that fails in turn), and again, until every
// cell keeps the limits. A failing cell is usually one of a few (the inner lips of a
// closed mouth, points a pixel apart moving against each other); scaling the whole field
// for it would throw away most of the edit. Returns false, with `flow` unchanged, if
// kRounds rounds did not suffice.
bool damp_locally(cv::Mat& flow, const CoarseGrid& grid, const FlowWarpSettings& settings) {
  constexpr int kRounds = 40;
  constexpr double kShrink = 0.8;
  const cv::Mat original = flow.clone();
  const cv::Mat neighbourhood = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  cv::Mat scale(flow.size(), CV_32F, cv::Scalar(1.0)), cells;
  for (int round = 0; round < kRounds; ++round) {
    if (grid_margin(flow, grid, settings, 1.0, &cells) >= 0) return true;
    // Cell (i, j) has the nodes i..i+1, j..j+1.
    const cv::Mat bad = cells < 0;
    cv::Mat failing = cv::Mat::zeros(flow.size(), CV_8U);
    for (const cv::Point corner : {cv::Point(0, 0), cv::Point(1, 0), cv::Point(0, 1), cv::Point(1, 1)}) {
      cv::Mat part = failing(cv::Rect(corner, bad.size()));
      cv::bitwise_or(part, bad, part);
    }
    cv::dilate(failing, failing, neighbourhood);
    const cv::Mat shrunk = scale * kShrink;
    shrunk.copyTo(scale, failing);
    cv::GaussianBlur(scale, scale, cv::Size(3, 3), 0, 0, cv::BORDER_REPLICATE);
    for (int j = 0; j < flow.rows; ++j)
      for (int i = 0; i < flow.cols; ++i) flow.at<cv::Vec2f>(j, i) = original.at<cv::Vec2f>(j, i) * scale.at<float>(j, i);
  }
  if (grid_margin(flow, grid, settings, 1.0) >= 0) return true;
  flow = original;
  return false;
}

}  // namespace

cv::Rect face_warp_region(const std::vector<cv::Point2f>& points, cv::Size image_size, double margin) {
  if (points.empty()) return {};
  const cv::Rect box = cv::boundingRect(points);  // integer box enclosing every point
  const int mx = static_cast<int>(std::ceil(margin * box.width));
  const int my = static_cast<int>(std::ceil(margin * box.height));
  const cv::Rect grown(box.x - mx, box.y - my, box.width + 2 * mx, box.height + 2 * my);
  return grown & cv::Rect(cv::Point(0, 0), image_size);
}

cv::Mat coarse_backward_flow(const FaceWarp& warp, cv::Size image_size,
                             const FlowWarpSettings& settings, const cv::Mat& image) {
  if (warp.source.size() != warp.target.size())
    throw InvalidArgument("coarse_backward_flow: source and target differ in size");
  const cv::Rect region = warp.region & cv::Rect(cv::Point(0, 0), image_size);
  if (region.width < 2 || region.height < 2) return {};
  const CoarseGrid grid = make_grid(region.size(), settings.grid_size);
  const Controls controls = make_controls(warp, region, settings.anchors_per_side);
  const bool moves = std::any_of(controls.displacement.begin(), controls.displacement.end(),
                                 [](const cv::Point2f& d) { return d.x != 0.f || d.y != 0.f; });
  if (!moves) return cv::Mat::zeros(grid.rows, grid.cols, CV_32FC2);

  cv::Mat flow;
  if (settings.interpolator == FlowInterpolator::kEdgeAware) {
    if (image.empty()) throw InvalidArgument("coarse_backward_flow: kEdgeAware needs the image");
    flow = edge_aware_flow(controls, grid, image(region));
  } else {
    flow = thin_plate_flow(controls, grid, settings.spline_regularization);
  }
  // Exactly zero on the outer ring: cv::resize replicates it over the border band, so
  // the region's edge is the identity and the edit has no seam.
  flow.row(0).setTo(cv::Scalar::all(0));
  flow.row(flow.rows - 1).setTo(cv::Scalar::all(0));
  flow.col(0).setTo(cv::Scalar::all(0));
  flow.col(flow.cols - 1).setTo(cv::Scalar::all(0));

  // Never fold nor stretch too far: damp around the failing cells, and if that does not
  // do, scale the whole field down (bisection on the scale) until it keeps the limits.
  if (!damp_locally(flow, grid, settings)) {
    double good = 0.0, bad = 1.0;
    for (int iteration = 0; iteration < 12; ++iteration) {
      const double mid = 0.5 * (good + bad);
      (grid_margin(flow, grid, settings, mid) >= 0 ? good : bad) = mid;
    }
    flow *= good;
  }
  return flow;
}

cv::Mat dense_flow(const cv::Mat& coarse, cv::Size region_size) {
  cv::Mat dense;
  cv::resize(coarse, dense, region_size, 0, 0, cv::INTER_LINEAR);
  return dense;
}

namespace {
// Calls visit(a, b, c, d) with the Jacobian [a b; c d] of p -> p + flow(p) at every pixel
// of a dense CV_32FC2 flow but its last row and column, by forward differences.
template <typename Visit>
void for_each_flow_jacobian(const cv::Mat& flow, Visit visit) {
  CV_Assert(flow.empty() || flow.type() == CV_32FC2);
  for (int y = 0; y + 1 < flow.rows; ++y) {
    const cv::Vec2f* row = flow.ptr<cv::Vec2f>(y);
    const cv::Vec2f* below = flow.ptr<cv::Vec2f>(y + 1);
    for (int x = 0; x + 1 < flow.cols; ++x)
      visit(1.0 + row[x + 1][0] - row[x][0], below[x][0] - row[x][0], row[x + 1][1] - row[x][1],
            1.0 + below[x][1] - row[x][1]);
  }
}
}  // namespace

double min_flow_jacobian(const cv::Mat& flow) {
  double lowest = 1.0;
  for_each_flow_jacobian(flow, [&](double a, double b, double c, double d) { lowest = std::min(lowest, a * d - b * c); });
  return lowest;
}

double max_flow_stretch(const cv::Mat& flow) {
  double largest = 1.0;
  for_each_flow_jacobian(flow, [&](double a, double b, double c, double d) {
    largest = std::max(largest, 1.0 / std::max(smaller_singular_value(a, b, c, d), 1e-9));
  });
  return largest;
}

void apply_backward_flow(const cv::Mat& source, const cv::Mat& flow, cv::Mat& destination, int interpolation) {
  CV_Assert(flow.type() == CV_32FC2 && source.size() == flow.size());
  CV_Assert(destination.size() == source.size() && destination.type() == source.type());
  cv::Mat map(flow.size(), CV_32FC2);
  for (int y = 0; y < flow.rows; ++y) {
    const cv::Vec2f* f = flow.ptr<cv::Vec2f>(y);
    cv::Vec2f* m = map.ptr<cv::Vec2f>(y);
    for (int x = 0; x < flow.cols; ++x) m[x] = cv::Vec2f(x + f[x][0], y + f[x][1]);
  }
  cv::Mat fixed_xy, fixed_fraction;
  cv::convertMaps(map, cv::noArray(), fixed_xy, fixed_fraction, CV_16SC2);
  cv::remap(source, destination, fixed_xy, fixed_fraction, interpolation, cv::BORDER_REPLICATE);
}

cv::Mat warp_faces(const cv::Mat& image, const std::vector<FaceWarp>& faces,
                   const FlowWarpSettings& settings) {
  cv::Mat output = image.clone();
  warp_faces_into(image, faces, settings, output);
  return output;
}

void warp_faces_into(const cv::Mat& image, const std::vector<FaceWarp>& faces,
                     const FlowWarpSettings& settings, cv::Mat& output) {
  CV_Assert(output.size() == image.size() && output.type() == image.type() && output.data != image.data);
  const cv::Rect bounds(cv::Point(0, 0), image.size());
  // Every face region starts from the input (a reused buffer may hold an older edit).
  for (const FaceWarp& face : faces) {
    const cv::Rect region = face.region & bounds;
    if (!region.empty()) image(region).copyTo(output(region));
  }
  std::vector<cv::Rect> warped;
  for (const FaceWarp& face : faces) {
    const cv::Rect region = face.region & bounds;
    if (region.empty() || face.source == face.target) continue;
    const cv::Mat coarse = coarse_backward_flow(face, image.size(), settings, image);
    if (coarse.empty() || cv::countNonZero(coarse.reshape(1)) == 0) continue;
    // Where an earlier face's region overlaps, warp what that face already produced.
    const bool overlaps = std::any_of(warped.begin(), warped.end(),
                                      [&](const cv::Rect& r) { return (r & region).area() > 0; });
    const cv::Mat source = overlaps ? output(region).clone() : image(region);
    cv::Mat destination = output(region);
    apply_backward_flow(source, dense_flow(coarse, region.size()), destination, settings.interpolation);
    warped.push_back(region);
  }
}

}  // namespace emotune
