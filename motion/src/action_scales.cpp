#include "emotune/motion/action_scales.h"

#include <stdexcept>
#include <tuple>

namespace emotune::motion {

std::pair<Vector, Vector> column_mean_and_scale(const Matrix& rows) {
  const Vector mean = rows.colwise().mean().transpose();
  const Vector sd = ((rows.rowwise() - mean.transpose()).colwise().squaredNorm() / rows.rows()).cwiseSqrt().transpose();
  return {mean, sd.unaryExpr([](double x) { return x > 1e-12 ? x : 1.0; })};
}

void ActionScales::fit(const Matrix& rows, const std::vector<std::string>& actions) {
  std::map<std::string, std::vector<Eigen::Index>> members;
  for (std::size_t i = 0; i < actions.size(); ++i)
    if (!mean.count(actions[i])) members[actions[i]].push_back(static_cast<Eigen::Index>(i));
  for (const auto& [action, idx] : members) {
    Matrix own(static_cast<Eigen::Index>(idx.size()), rows.cols());
    for (std::size_t k = 0; k < idx.size(); ++k) own.row(k) = rows.row(idx[k]);
    std::tie(mean[action], scale[action]) = column_mean_and_scale(own);
  }
}

Matrix ActionScales::apply(const Matrix& rows, const std::vector<std::string>& actions) const {
  Matrix out(rows.rows(), rows.cols());
  for (Eigen::Index i = 0; i < rows.rows(); ++i) {
    const auto m = mean.find(actions.at(i));
    if (m == mean.end()) throw InvalidArgument("no ranker input scales for action '" + actions[i] + "'");
    out.row(i) = (rows.row(i) - m->second.transpose()).cwiseQuotient(scale.at(actions[i]).transpose());
  }
  return out;
}

}  // namespace emotune::motion
