// Output formatting of the flexlink CLI (formatting.hpp).
#include "formatting.hpp"

#include <charconv>
#include <vector>

namespace flexlink::tools {

void appendNumber(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

const char* modelName(const DynamicArm& arm) { return flexlink::modelName(arm.model()); }

std::string columnName(const DynamicArm& arm, int k, bool rate) {
  return (rate ? "d" : "") + coordinateName(arm, k);
}

Json matrixJson(const Eigen::MatrixXd& m) {
  Json rows = Json::array();
  for (int r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}
Json vectorJson(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

}  // namespace flexlink::tools
