#pragma once
/// \file
/// Writers of a Convergence: CSV, JSON, Markdown and two log-log SVG plots.
#include <string>
#include <vector>

#include "gearvib/studies/convergence.hpp"

namespace gearvib::studies {

/// One row per run and measured mode, then the lumped model's: model, order, sizes, cells,
/// coordinates, seconds, peak_rss_mb, mode, frequency_hz, weighted_mac, limit_hz, relative_error.
std::string convergence_csv(const Convergence& c);
/// Limits, every run (frequencies, errors, health) and the lumped model.
std::string convergence_json(const Convergence& c);
/// The limits table, the runs table and the numerical health.
std::string convergence_markdown(const Convergence& c);
/// The largest error over the measured modes against run time, one line per order and the lumped point.
std::string convergence_svg(const Convergence& c);
/// Each mode's error against run time (highest order solid, lower dashed, lumped as squares).
std::string convergence_modes_svg(const Convergence& c);
/// The names of the files write_convergence_report() writes.
std::vector<std::string> convergence_report_files();
/// Writes convergence_report_files() into the existing folder `dir`, refusing `inputs`.
void write_convergence_report(const Convergence& c, const std::string& dir, const std::vector<std::string>& inputs);

}  // namespace gearvib::studies
