#include "reading_order.h"

#include <algorithm>
#include <numeric>

namespace emotune::studio {

std::vector<int> reading_order(const std::vector<QRectF>& boxes) {
  std::vector<int> by_top(boxes.size());
  std::iota(by_top.begin(), by_top.end(), 0);
  std::stable_sort(by_top.begin(), by_top.end(), [&](int a, int b) { return boxes[a].top() < boxes[b].top(); });
  std::vector<int> order;
  order.reserve(boxes.size());
  for (size_t first = 0; first < by_top.size();) {
    size_t end = first + 1;
    while (end < by_top.size() && boxes[by_top[end]].center().y() <= boxes[by_top[first]].bottom()) ++end;
    std::vector<int> row(by_top.begin() + std::ptrdiff_t(first), by_top.begin() + std::ptrdiff_t(end));
    std::stable_sort(row.begin(), row.end(), [&](int a, int b) { return boxes[a].center().x() < boxes[b].center().x(); });
    order.insert(order.end(), row.begin(), row.end());
    first = end;
  }
  return order;
}

}  // namespace emotune::studio
