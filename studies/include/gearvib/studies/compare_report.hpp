#pragma once
/// \file
/// Writers of a Comparison: a text table, JSON, and the report folder (report.html with the
/// plots inline, report.md beside the same SVG files, CSV and JSON).
#include <string>
#include <vector>

#include "gearvib/lumped/plot_svg.hpp"
#include "gearvib/studies/comparison.hpp"

namespace gearvib::studies {

/// Both models' health warnings (health.hpp) and a rigid-body count that differs between them.
std::vector<std::string> health_warnings(const Comparison& run);
/// The pairs as text: one line per lumped mode in the band, the unpaired FE modes, the warnings.
std::string correlation_table(const Comparison& run);
/// Everything the comparison found as JSON (correlation.json of the report).
std::string correlation_json(const Comparison& run);
/// The reports' HTML style sheet.
const char* report_style();
/// The marks of a Δf chart (percent): the ±`tolerance` lines, the `failed` bars red, and the
/// axis ended at 10 tolerances, a longer bar broken with its value, so one outlier does not
/// flatten the band. compare's and update's reports share it.
io::BarChartOptions delta_chart_options(double tolerance, std::vector<bool> failed);
/// The names of the files write_compare_report() writes, for checking the folder first.
std::vector<std::string> compare_report_files();
/// Writes compare_report_files() into the existing folder `dir` (io::write_output, refusing the
/// scene itself).
void write_compare_report(const Comparison& run, const std::string& dir);

}  // namespace gearvib::studies
