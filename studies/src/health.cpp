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

std::vector<std::string> fe_health_warnings(const fem::Solution& fe, int used) {
  std::vector<std::string> w;
  const bool judged_part = used >= 0 && used < fe.residuals.size();
  const double residual = judged_part ? (used > 0 ? fe.residuals.head(used).maxCoeff() : 0.0) : fe.max_residual;
  if (residual > fe.residual_tolerance)
    w.push_back("FE residual " + io::format("%.1e", residual) + " above " + io::format("%.0e", fe.residual_tolerance) +
                (judged_part ? " (over the " + std::to_string(used) + " modes used)" : ""));
  // the fewest digits claimed on a flexible mode that is used
  if (const auto digits = fem::digits_warning(fe, judged_part ? used : -1, fe.min_digits_required)) w.push_back("FE " + to_string(*digits, fe));
  if (fe.orthogonality > fe.orthogonality_tolerance)
    w.push_back("FE orthogonality " + io::format("%.1e", fe.orthogonality) + " above " +
                io::format("%.0e", fe.orthogonality_tolerance));
  // the solver's own reasons but those judged here (its residual, orthogonality, digits, rigid count)
  if (fe.status == Status::failed) w.push_back("FE solve: " + fe.message);
  using Kind = fem::SolverWarning::Kind;
  for (const auto& reason : fe.warnings)
    if (reason.kind != Kind::residual && reason.kind != Kind::orthogonality && reason.kind != Kind::frequency_digits &&
        reason.kind != Kind::rigid_count)
      w.push_back("FE solve: " + to_string(reason, fe));
  if (fe.expected_rigid >= 0 && fe.n_rigid != fe.expected_rigid)
    w.push_back("FE rigid-body modes " + std::to_string(fe.n_rigid) + ", the structure has " + std::to_string(fe.expected_rigid));
  return w;
}

}  // namespace gearvib::studies
