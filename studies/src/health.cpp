#include "gearvib/studies/health.hpp"

#include "gearvib/core/format.hpp"

namespace gearvib::studies {

std::vector<std::string> lumped_health_warnings(const lumped::ModalResult& m, const lumped::ModalOptions& o) {
  std::vector<std::string> w;
  const std::string limit = io::format("%.0e", o.accuracy_tolerance);
  if (m.max_residual > o.accuracy_tolerance)
    w.push_back("lumped residual " + io::format("%.1e", m.max_residual) + " above " + limit);
  if (m.orthogonality_error > o.accuracy_tolerance)
    w.push_back("lumped orthogonality " + io::format("%.1e", m.orthogonality_error) + " above " + limit);
  if (m.min_digits < o.min_digits)
    w.push_back("lumped frequencies keep only " + io::format("%.1f", m.min_digits) + " digits");
  return w;
}

std::vector<std::string> fe_health_warnings(const fem::Solution& fe) {
  std::vector<std::string> w;
  if (fe.max_residual > fe.residual_tolerance)
    w.push_back("FE residual " + io::format("%.1e", fe.max_residual) + " above " + io::format("%.0e", fe.residual_tolerance));
  if (fe.orthogonality > fe.orthogonality_tolerance)
    w.push_back("FE orthogonality " + io::format("%.1e", fe.orthogonality) + " above " +
                io::format("%.0e", fe.orthogonality_tolerance));
  if (fe.status != Status::success) w.push_back("FE solve: " + fe.message);
  if (fe.expected_rigid >= 0 && fe.n_rigid != fe.expected_rigid)
    w.push_back("FE rigid-body modes " + std::to_string(fe.n_rigid) + ", the structure has " + std::to_string(fe.expected_rigid));
  return w;
}

}  // namespace gearvib::studies
