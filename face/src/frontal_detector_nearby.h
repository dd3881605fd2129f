// FrontalDetector::nearby (frontal_detector.h): dlib's frontal detector scanned only near a
// box. Included, after dlib's frontal detector header, by frontal_detector.cpp and
// frontal_detector_avx2.cpp inside a namespace of their own: each build compiles this code
// with its own dlib (frontal_detector_avx2.cpp says why the AVX2 one needs names of its
// own). Hence no #pragma once and no includes.
//
// Every step is dlib's own code on a crop, and the crops are chosen so that each scanned
// score is the full scan's to the bit (checked by FrontalDetector.NearbyFindsTheFullScansFacesToTheBit):
// - the pyramid levels are dlib's pyramid_down<6> of the whole image (cheap; a crop's
//   bilinear steps would differ from the whole level's);
// - fHOG is local (gradients, 8-pixel cells, 2x2-cell block norms), so a pixel crop that
//   starts on the cell grid, a cell before the first cell needed, and ends a few cells after
//   the last gives the same features inside; near the level's border it reaches the border;
// - dlib's separable filters sum 8 columns at once in another order than their scalar tail,
//   so the feature crop starts a multiple of 8 cells from the level's and ends where its last
//   8-column block does (or where the level's does, when a position is in the level's tail).
using NearbyFilterBank = dlib::scan_fhog_pyramid<dlib::pyramid_down<6>>::fhog_filterbank;

std::vector<NearbyFilterBank> nearby_filter_banks(const dlib::frontal_face_detector& detector) {
  std::vector<NearbyFilterBank> banks;
  for (unsigned long i = 0; i < detector.num_detectors(); ++i)
    banks.push_back(detector.get_scanner().build_fhog_filterbank(detector.get_w(i)));
  return banks;
}

std::vector<FrontalDetection> detect_nearby(const dlib::frontal_face_detector& detector,
                                            const std::vector<NearbyFilterBank>& banks, const cv::Mat& grey,
                                            const cv::Rect& box, const NearbyScan& scan) {
  const auto& scanner = detector.get_scanner();
  const long cell = static_cast<long>(scanner.get_cell_size());
  // The window in cells, as scan_fhog_pyramid::compute_fhog_window_size (private in dlib).
  const dlib::rectangle window = dlib::grow_rect(
      dlib::image_to_fhog(dlib::centered_rect(dlib::point(0, 0), scanner.get_detection_window_width(),
                                              scanner.get_detection_window_height()),
                          static_cast<int>(cell), 1, 1),
      static_cast<long>(scanner.get_padding()));
  const long width = static_cast<long>(window.width()), height = static_cast<long>(window.height());
  const long box_width = width - 2 * static_cast<long>(scanner.get_padding());
  const long box_height = height - 2 * static_cast<long>(scanner.get_padding());
  const auto& extractor = scanner.get_feature_extractor();
  const dlib::pyramid_down<6> pyramid;
  // A window position's box in the image, as detect_from_fhog_pyramid maps it.
  const auto position_box = [&](long c, long r, unsigned long level) {
    dlib::rectangle rect = extractor.feats_to_image(dlib::centered_rect(dlib::point(c, r), box_width, box_height),
                                                   static_cast<int>(cell), static_cast<int>(height),
                                                   static_cast<int>(width));
    rect = pyramid.rect_up(rect, level);
    return rect;
  };

  const dlib::cv_image<unsigned char> image(grey);
  unsigned long level_count = 0;  // as create_fhog_pyramid
  for (dlib::rectangle rect = dlib::get_rect(image);;) {
    rect = pyramid.rect_down(rect);
    ++level_count;
    if (!(rect.width() >= scanner.get_min_pyramid_layer_width() &&
          rect.height() >= scanner.get_min_pyramid_layer_height() && level_count < scanner.get_max_pyramid_levels()))
      break;
  }
  // The valid positions of a level's padded feature planes: float_spatially_filter_image_separable's non-border.
  const long first_col = width / 2, first_row = height / 2;
  // A position whose box lies at positive image coordinates (fhog_to_image rounds
  // negative ones the other way, which makes boxes at the border larger).
  const long ref_col = first_col + width, ref_row = first_row + height;
  unsigned long face_level = 0;
  double nearest = std::numeric_limits<double>::infinity();
  for (unsigned long l = 0; l < level_count; ++l) {
    const double off = std::abs(std::log(static_cast<double>(position_box(ref_col, ref_row, l).width()) / box.width));
    if (off < nearest) nearest = off, face_level = l;
  }
  const unsigned long below = static_cast<unsigned long>(std::max(scan.levels_below, 0));
  const unsigned long first_level = face_level > below ? face_level - below : 0;
  const unsigned long last_level =
      std::min(level_count - 1, face_level + static_cast<unsigned long>(std::max(scan.levels_above, 0)));

  std::vector<dlib::rect_detection> found;
  dlib::array<dlib::array2d<float>> hog, planes;
  dlib::array2d<float> saliency;
  const auto scan_level = [&](const auto& level_image, unsigned long level) {
    const long nr = dlib::num_rows(level_image), nc = dlib::num_columns(level_image);
    // The level's feature planes, as extract_fhog_features sizes them.
    const long hog_nr = std::max(static_cast<long>(static_cast<float>(nr) / static_cast<float>(cell) + 0.5f) - 2, 0L);
    const long hog_nc = std::max(static_cast<long>(static_cast<float>(nc) / static_cast<float>(cell) + 0.5f) - 2, 0L);
    if (hog_nr == 0 || hog_nc == 0) return;
    const long pad_rows = (height - 1) / 2, pad_cols = (width - 1) / 2;
    const long planes_nr = hog_nr + height - 1, planes_nc = hog_nc + width - 1;
    const long last_col = planes_nc - (width - 1) / 2, last_row = planes_nr - (height - 1) / 2;  // exclusive
    // The positions: around the one whose box centre is nearest the box's.
    const dlib::rectangle reference = position_box(ref_col, ref_row, level);
    const double step = static_cast<double>(cell) * std::pow(6.0 / 5.0, static_cast<double>(level));
    const long c0 = ref_col + std::lround((box.x + box.width / 2.0 - dlib::dcenter(reference).x()) / step);
    const long r0 = ref_row + std::lround((box.y + box.height / 2.0 - dlib::dcenter(reference).y()) / step);
    const long ca = std::max(first_col, c0 - scan.cells), cb = std::min(last_col - 1, c0 + scan.cells);
    const long ra = std::max(first_row, r0 - scan.cells), rb = std::min(last_row - 1, r0 + scan.cells);
    if (ca > cb || ra > rb) return;

    // The feature crop the filters run on: 8-column blocks aligned with the level's.
    long simd_end = first_col;  // the level's 8-column blocks end here; its scalar tail follows
    while (simd_end < last_col - 7) simd_end += 8;
    const long fx0 = (ca - first_col) / 8 * 8, fy0 = ra - first_row;
    long fw = first_col + (cb - fx0 - first_col) / 8 * 8 + 8 + (width - 1) / 2;
    if (cb >= simd_end || fx0 + fw > planes_nc) fw = planes_nc - fx0;
    const long fh = std::min(rb - fy0 + (height - 1) / 2 + 1, planes_nr - fy0);

    // The pixel crop whose features are exact on the cells the scanned windows read.
    const long xa = std::max(ca - first_col - pad_cols, 0L), xb = std::min(cb + (width - first_col - 1) - pad_cols, hog_nc - 1);
    const long ya = std::max(ra - first_row - pad_rows, 0L), yb = std::min(rb + (height - first_row - 1) - pad_rows, hog_nr - 1);
    const auto crop_range = [&](long a, long b, long size, long slack) {
      const long start = a >= 1 ? cell * (a - 1) : 0;
      const long needed = cell * (b + 2) + cell + 5;  // the last cell's pixels and their gradients
      long end = start + (needed - start + cell - 1) / cell * cell + slack;
      if (end >= size - 2 * cell) end = size;
      return std::make_pair(start, end);
    };
    const auto [px0, px1] = crop_range(xa, xb, nc, 2 * cell);  // fHOG's 8-pixel blocks have a scalar tail too
    const auto [py0, py1] = crop_range(ya, yb, nr, cell);
    dlib::extract_fhog_features(dlib::sub_image(level_image, dlib::rectangle(px0, py0, px1 - 1, py1 - 1)), hog,
                                static_cast<int>(cell), static_cast<int>(height), static_cast<int>(width));
    if (hog.size() == 0) return;
    const long kx = px0 / cell, ky = py0 / cell;  // the crop's first cell in the level's
    planes.resize(hog.size());
    for (unsigned long p = 0; p < hog.size(); ++p) {
      planes[p].set_size(fh, fw);
      for (long y = 0; y < fh; ++y)
        for (long x = 0; x < fw; ++x) {
          // padded level coordinates -> unpadded cell -> the crop's padded coordinates
          const long hx = fx0 + x - pad_cols, hy = fy0 + y - pad_rows;
          const long cx = hx - kx + pad_cols, cy = hy - ky + pad_rows;
          const bool inside = hx >= 0 && hx < hog_nc && hy >= 0 && hy < hog_nr && cx >= 0 && cx < hog[p].nc() &&
                              cy >= 0 && cy < hog[p].nr();
          planes[p][y][x] = inside ? hog[p][cy][cx] : 0.0f;
        }
    }
    for (unsigned long i = 0; i < banks.size(); ++i) {
      const double thresh = detector.get_w(i)(scanner.get_num_dimensions());
      dlib::impl::apply_filters_to_fhog(banks[i], planes, saliency);
      for (long r = ra; r <= rb; ++r)
        for (long c = ca; c <= cb; ++c)
          if (saliency[r - fy0][c - fx0] >= thresh) {
            dlib::rect_detection d;
            d.detection_confidence = saliency[r - fy0][c - fx0] - thresh;
            d.weight_index = i;
            d.rect = position_box(c, r, level);
            found.push_back(d);
          }
    }
  };

  dlib::array2d<unsigned char> previous, current;
  for (unsigned long l = 0; l <= last_level; ++l) {
    if (l == 1) pyramid(image, current);
    if (l >= 2) {
      dlib::swap(previous, current);
      pyramid(previous, current);
    }
    if (l < first_level) continue;
    if (l == 0)
      scan_level(image, l);
    else
      scan_level(current, l);
  }
  // object_detector's non-max suppression.
  std::sort(found.rbegin(), found.rend());
  std::vector<dlib::rect_detection> kept;
  for (const dlib::rect_detection& d : found) {
    bool overlaps = false;
    for (const dlib::rect_detection& k : kept) overlaps = overlaps || detector.get_overlap_tester()(k.rect, d.rect);
    if (!overlaps) kept.push_back(d);
  }
  return frontal_detections(kept);
}
