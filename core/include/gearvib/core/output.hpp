#pragma once
/// \file
/// Writing output files safely: nothing a user wrote is overwritten, no half file is left.

#include <string>
#include <vector>

namespace gearvib::io {

/// Throws InputError when `path` cannot take output: one of `inputs`, a directory, or in a
/// folder that does not exist. Long runs call it before they start.
void check_output_path(const std::string& path, const std::vector<std::string>& inputs);
/// Writes `content` to `path`: "-" is standard output; a FIFO or a device (such as /dev/stdout)
/// is written to directly; a file is replaced through a temporary file and a rename, so that a
/// failed write leaves no half file, and keeps its permissions; a symbolic link is written
/// through to its target and kept. Throws InputError when `path` is one of `inputs` (nothing a
/// user wrote is overwritten), a directory, or cannot be written.
void write_output(const std::string& path, const std::string& content, const std::vector<std::string>& inputs);
/// Creates the folder `dir` (and its parents) for the files `names`, after checking each
/// (check_output_path). Throws InputError naming `what` ("report", "output") when `dir` is a
/// file or cannot be created.
void prepare_output_folder(const std::string& dir, const std::vector<std::string>& names,
                           const std::vector<std::string>& inputs, const std::string& what = "output");
/// Creates the folder of the file prefix `prefix` ("plots/n1_" → plots/, "plots/" → plots/; none
/// for "n1_"), as prepare_output_folder() does, and checks each file `prefix` + suffix.
void prepare_output_prefix(const std::string& prefix, const std::vector<std::string>& suffixes,
                           const std::vector<std::string>& inputs);

}  // namespace gearvib::io
